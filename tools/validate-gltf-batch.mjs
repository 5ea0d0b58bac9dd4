// Runs the official Khronos glTF validator (npm package `gltf-validator`) on every file
// listed, one path a line, in the file given as the only argument, in one process (one
// process per file would take most of a test's time). External resources are read relative
// to each file. Prints one JSON line per file: {"file", "errors": [{"code", "pointer"}]}, or
// {"file", "exception"} where the validator throws.
// Used by `tests/gltf_validator_agreement.rs`, with NODE_PATH pointing at the package.
import fs from 'fs';
import path from 'path';
import { createRequire } from 'module';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const list = fs.readFileSync(process.argv[2], 'utf8').split('\n').filter((l) => l.length > 0);
for (const file of list) {
  try {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      maxIssues: 0,
      writeTimestamp: false,
      externalResourceFunction: (uri) => new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)),
          (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
      }),
    });
    const errors = report.issues.messages
      .filter((m) => m.severity === 0)
      .map((m) => ({ code: m.code, pointer: m.pointer || '' }));
    console.log(JSON.stringify({ file, errors }));
  } catch (e) {
    console.log(JSON.stringify({ file, exception: String(e) }));
  }
}
