// Run the Khronos glTF Validator on each file named on the command line; print one JSON object per file:
// {"file", "errors", "warnings", "messages": [the first errors and warnings, "CODE at POINTER: message"]}.
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

for (const file of process.argv.slice(2)) {
    const bytes = new Uint8Array(await readFile(file));
    const report = await validator.validateBytes(bytes, {
        uri: path.basename(file),
        maxIssues: 100,
        externalResourceFunction: (uri) => readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)))
            .then((data) => new Uint8Array(data)),
    });
    const messages = report.issues.messages
        .filter((m) => m.severity <= 1)
        .map((m) => `${m.code} at ${m.pointer ?? ""}: ${m.message}`);
    console.log(JSON.stringify({ file, errors: report.issues.numErrors, warnings: report.issues.numWarnings,
                                 infos: report.issues.numInfos, messages }));
}
