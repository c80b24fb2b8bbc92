// Writes npm's `bunny` (the Stanford bunny as {positions, cells}) as a Wavefront OBJ.
// usage: node scripts/bunny_to_obj.js PATH_TO_bunny_PACKAGE OUT.obj
'use strict';
const fs = require('fs');
const path = require('path');
const [pkg, out] = process.argv.slice(2);
if (!pkg || !out) {
  console.error('usage: bunny_to_obj.js BUNNY_PACKAGE_DIR OUT.obj');
  process.exit(2);
}
const bunny = require(path.resolve(pkg));
const lines = ['# Stanford bunny from the npm package "bunny"'];
for (const p of bunny.positions) lines.push(`v ${p[0]} ${p[1]} ${p[2]}`);
for (const c of bunny.cells) lines.push(`f ${c[0] + 1} ${c[1] + 1} ${c[2] + 1}`);
const tmp = out + '.tmp';
fs.writeFileSync(tmp, lines.join('\n') + '\n');
fs.renameSync(tmp, out);
console.log(`bunny_to_obj: wrote ${out} (${bunny.positions.length} vertices, ${bunny.cells.length} faces)`);
