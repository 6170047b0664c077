// eulerlab line-protocol adapter for JavaScript libraries: node adapter.js three|gl-matrix
// Request:  compose <seq> <n> values... | decompose <seq> <n> values...
// Response: ok <n> row row ...   (a row is its numbers, or one "!message" token)
"use strict";
const readline = require("readline");
const lib = process.argv[2];

function fmt(x) {
  if (Number.isNaN(x)) return "NaN";
  if (x === Infinity) return "Infinity";
  if (x === -Infinity) return "-Infinity";
  return String(x);
}

function err(e) {
  return "!" + String(e && e.message ? e.message : e).replace(/\s+/g, "_");
}

let impl;
if (lib === "three") {
  const THREE = require("three");
  // three's Euler(x, y, z, order) with order "ZYX" is R = Rz(z) Ry(y) Rx(x): eulerlab's intrinsic
  // "ZYX" with the angles in sequence order; only the six Tait-Bryan orders exist.
  const byAxis = (seq, a) => {
    const v = { X: 0, Y: 0, Z: 0 };
    for (let i = 0; i < 3; i++) v[seq[i]] = a[i];
    return v;
  };
  impl = {
    compose(seq, a) {
      const v = byAxis(seq, a);
      const m = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(v.X, v.Y, v.Z, seq));
      const e = m.elements; // column-major
      return [e[0], e[4], e[8], e[1], e[5], e[9], e[2], e[6], e[10]];
    },
    decompose(seq, r) {
      const m = new THREE.Matrix4().set(r[0], r[1], r[2], 0, r[3], r[4], r[5], 0, r[6], r[7], r[8], 0, 0, 0, 0, 1);
      const e = new THREE.Euler().setFromRotationMatrix(m, seq);
      const v = { X: e.x, Y: e.y, Z: e.z };
      return [v[seq[0]], v[seq[1]], v[seq[2]]];
    },
  };
} else if (lib === "gl-matrix") {
  const { quat, mat3 } = require("gl-matrix");
  // quat.fromEuler(out, x, y, z, order) takes degrees and an order string; compose only (the
  // library has no Euler getter). Default Float32Array storage, as users get it.
  impl = {
    compose(seq, a) {
      const v = { x: 0, y: 0, z: 0 };
      for (let i = 0; i < 3; i++) v[seq[i].toLowerCase()] = a[i];
      const q = quat.fromEuler(quat.create(), v.x, v.y, v.z, seq.toLowerCase());
      const m = mat3.fromQuat(mat3.create(), q); // column-major
      return [m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]].map(Number);
    },
  };
} else {
  process.stderr.write("usage: node adapter.js three|gl-matrix\n");
  process.exit(2);
}

const rl = readline.createInterface({ input: process.stdin });
rl.on("line", (line) => {
  const t = line.trim().split(/\s+/);
  const op = t[0], seq = t[1], n = parseInt(t[2], 10);
  const width = op === "compose" ? seq.length : 9;
  const out = ["ok", String(n)];
  for (let i = 0; i < n; i++) {
    const row = t.slice(3 + i * width, 3 + (i + 1) * width).map(Number);
    try {
      if (!impl[op]) throw new Error(lib + " has no " + op);
      out.push(impl[op](seq, row).map(fmt).join(" "));
    } catch (e) {
      out.push(err(e));
    }
  }
  process.stdout.write(out.join(" ") + "\n");
});
