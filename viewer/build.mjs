// Bundles the viewer (src/main.js and three.js from node_modules) into python/ressort/viewer/dist/,
// which `ressort view` serves: viewer.js, viewer.css, index.html. No network is needed at run time.
//   node viewer/build.mjs          minified bundle
//   node viewer/build.mjs --dev    with a source map, not minified

import { copyFileSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as esbuild from 'esbuild';

const here = dirname(fileURLToPath(import.meta.url));
const out = join(here, '..', 'python', 'ressort', 'viewer', 'dist');
const dev = process.argv.includes('--dev');

mkdirSync(out, { recursive: true });
await esbuild.build({
  entryPoints: [join(here, 'src', 'main.js')],
  bundle: true,
  format: 'esm',
  target: ['es2022'],
  minify: !dev,
  sourcemap: dev,
  legalComments: 'eof',
  outfile: join(out, 'viewer.js'),
  logLevel: 'warning',
});
copyFileSync(join(here, 'src', 'index.html'), join(out, 'index.html'));
copyFileSync(join(here, 'src', 'style.css'), join(out, 'viewer.css'));
const three = JSON.parse(readFileSync(join(here, 'node_modules', 'three', 'package.json'), 'utf8')).version;
writeFileSync(join(out, 'build.json'), `${JSON.stringify({ three, dev }, null, 1)}\n`);
console.log(`viewer bundled into ${out} (three ${three}${dev ? ', dev' : ''})`);
