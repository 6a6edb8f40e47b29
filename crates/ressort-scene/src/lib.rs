//! ressort-scene: scene descriptions shared by scene files, the CLI and the Python API.
//!
//! Format version 1 (see `docs/` and the scene-format contract). For now it holds the integrator names
//! and the settings every front end reads; the parser and validator grow here section by section.
#![forbid(unsafe_code)]

pub use ressort_core::IntegratorKind;

/// The scene format version this build reads.
pub const FORMAT_VERSION: u32 = 1;

/// Parses an integrator name as written in a scene file, the CLI or Python.
pub fn parse_integrator(name: &str) -> Result<IntegratorKind, String> {
    IntegratorKind::from_name(name).map_err(|e| e.message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_integrator_name_round_trips_and_unknown_names_list_the_valid_ones() {
        for kind in IntegratorKind::ALL {
            assert_eq!(parse_integrator(kind.name()), Ok(kind));
        }
        let err = parse_integrator("rk5").unwrap_err();
        assert!(err.contains("\"rk5\"") && err.contains("step_doubling"), "{err}");
    }
}
