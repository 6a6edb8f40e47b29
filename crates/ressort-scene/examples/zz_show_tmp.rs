fn main() {
    for a in std::env::args().skip(1) {
        match ressort_scene::load_scene_file(std::path::Path::new(&a)) {
            Ok(s) => println!("OK {a} warnings={:?}", s.warnings),
            Err(e) => println!("{e}"),
        }
    }
}
