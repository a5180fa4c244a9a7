// Bundles the dashboard (src/) with esbuild into OUTDIR: index.html and assets/app-HASH.{js,css}
// (content-hashed names: the daemon serves /assets/ as immutable, index.html as no-cache).
// Usage: node build.mjs OUTDIR [NODE_MODULES_DIR]; CMake runs it with the node_modules that
// `npm ci` put in the build folder, so the source tree stays clean. Works offline.
import { createRequire } from 'node:module';
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const [outArg, modulesArg] = process.argv.slice(2);
if (!outArg) {
  console.error('usage: node build.mjs OUTDIR [NODE_MODULES_DIR]');
  process.exit(2);
}
const outdir = resolve(outArg);
const nodeModules = resolve(modulesArg ?? join(here, 'node_modules'));
const esbuild = createRequire(join(nodeModules, 'noop.js'))('esbuild');

rmSync(outdir, { recursive: true, force: true });
mkdirSync(join(outdir, 'assets'), { recursive: true });
const result = await esbuild.build({
  entryPoints: { app: join(here, 'src/main.js') },
  bundle: true,
  format: 'esm',
  minify: true,
  target: ['chrome100', 'firefox100', 'safari15'],
  outdir: join(outdir, 'assets'),
  entryNames: '[name]-[hash]',
  nodePaths: [nodeModules],
  metafile: true,
  legalComments: 'eof',  // uPlot's MIT notice stays in the bundle
  logLevel: 'warning',
});
const outputs = Object.keys(result.metafile.outputs).map((p) => basename(p));
const js = outputs.find((n) => n.endsWith('.js'));
const css = outputs.find((n) => n.endsWith('.css'));
if (!js || !css) throw new Error(`esbuild wrote no app js/css: ${outputs.join(', ')}`);
const html = readFileSync(join(here, 'index.html'), 'utf8')
  .replace('%APP_JS%', `/assets/${js}`)
  .replace('%APP_CSS%', `/assets/${css}`);
writeFileSync(join(outdir, 'index.html'), html);
console.log(`web/ui: ${join(outdir, 'index.html')}, assets/${js}, assets/${css}`);
