// Runs the official Khronos glTF validator (npm package `gltf-validator`) on each file given
// and prints one JSON line per file: {"file", "errors", "warnings", "infos", "messages"}.
// `make test` installs the package under ~/.cache/yamidama/node when npm is present; the
// test `content::baked_files_pass_the_gltf_validator` runs this with NODE_PATH pointing there.
import fs from 'fs';
import { createRequire } from 'module';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { maxIssues: 100 });
  const messages = report.issues.messages
    .filter((m) => m.severity <= 1)
    .map((m) => `${m.code} at ${m.pointer}: ${m.message}`);
  console.log(JSON.stringify({
    file,
    errors: report.issues.numErrors,
    warnings: report.issues.numWarnings,
    infos: report.issues.numInfos,
    messages,
  }));
}
