// Build TypeScript projects in one process, each as `tsc -p PROJECT --noUnusedLocals --noUnusedParameters`
// would (its own tsconfig.json, the unused-name checks on): tests/test_fix.py builds the 24 conventions'
// fixes of a form at once, the library files (lib.*.d.ts, @types/node) parsed once for all.
//
//   node tsc_each.js TYPESCRIPT_PACKAGE_FOLDER PROJECT...
//
// Prints a JSON object: each project -> its diagnostics as text ("" where it built without one).
"use strict";
const path = require("path");

const ts = require(process.argv[2]);
const shared = new Map(); // the parsed files below node_modules, by real path: the same for every project
const result = {};
for (const project of process.argv.slice(3)) {
  const config = ts.getParsedCommandLineOfConfigFile(
    path.join(project, "tsconfig.json"), { noUnusedLocals: true, noUnusedParameters: true },
    { ...ts.sys, onUnRecoverableConfigFileDiagnostic: (d) => { throw new Error(ts.flattenDiagnosticMessageText(d.messageText, "\n")); } });
  const compiler = ts.createCompilerHost(config.options);
  const read = compiler.getSourceFile;
  compiler.getSourceFile = (file, version, onError) => {
    if (!file.includes("node_modules")) return read(file, version, onError);
    const real = ts.sys.realpath ? ts.sys.realpath(file) : file;
    if (!shared.has(real)) shared.set(real, read(file, version, onError));
    return shared.get(real);
  };
  const program = ts.createProgram(config.fileNames, config.options, compiler);
  const emitted = program.emit();
  const diagnostics = [...config.errors, ...ts.getPreEmitDiagnostics(program), ...emitted.diagnostics];
  result[project] = ts.formatDiagnostics(diagnostics, {
    getCanonicalFileName: (f) => f, getCurrentDirectory: () => project, getNewLine: () => "\n" });
}
process.stdout.write(JSON.stringify(result));
