// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Builds the page template of `recur3d view`: bundles src/viewer.js with three.js (from
// node_modules, installed by `npm ci` from package-lock.json) into one minified script with
// esbuild, and inlines it and src/viewer.css into src/template.html. Offline: it reads only
// local files.
//
//   node build.mjs --out FILE.html
//
// The result still holds two markers that recur3d fills in: __RECUR3D_TITLE__ (in <title>) and
// <!--RECUR3D_DATA--> (the data scripts). The script must not be able to end its own <script>
// element: "</script" is written "<\/script", and a bundle holding "<!--" stops the build.
import * as esbuild from 'esbuild';
import { mkdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const outIndex = args.indexOf('--out');
if (outIndex < 0 || !args[outIndex + 1]) {
    console.error('usage: node build.mjs --out FILE.html');
    process.exit(2);
}
const out = args[outIndex + 1];

function die(message) {
    console.error('web/build.mjs: ' + message);
    process.exit(1);
}

const result = await esbuild.build({
    entryPoints: [join(here, 'src', 'viewer.js')],
    bundle: true,
    minify: true,
    format: 'iife',
    target: ['chrome100', 'firefox100', 'safari15'],
    legalComments: 'eof',  // three.js's license notice stays in the page
    write: false,
    logLevel: 'warning',
});
let script = result.outputFiles[0].text;
// A "</script" inside a string or regular expression would end the inline script element;
// "<\/script" means the same in both. "<!--" has no such rewrite (it could be a regular
// expression with the u flag), so it stops the build.
script = script.replace(/<\/script/gi, '<\\/script');
if (/<\/script|<!--/i.test(script)) die('the bundle holds "</script" or "<!--"');

const template = readFileSync(join(here, 'src', 'template.html'), 'utf8');
const style = readFileSync(join(here, 'src', 'viewer.css'), 'utf8');
for (const marker of ['/*RECUR3D_STYLE*/', '/*RECUR3D_SCRIPT*/', '__RECUR3D_TITLE__', '<!--RECUR3D_DATA-->'])
    if (template.split(marker).length !== 2) die('src/template.html must hold ' + marker + ' exactly once');
for (const marker of ['__RECUR3D_TITLE__', '<!--RECUR3D_DATA-->'])
    if (script.includes(marker) || style.includes(marker)) die('the bundle holds the marker ' + marker);

// Function replacements: "$&" and friends in the script must stay as they are.
const page = template.replace('/*RECUR3D_STYLE*/', () => style).replace('/*RECUR3D_SCRIPT*/', () => script);
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out + '.tmp', page);
renameSync(out + '.tmp', out);
console.log('web/build.mjs: wrote ' + out + ' (' + page.length + ' bytes, script ' + script.length + ')');
