// eulerlab line-protocol adapter for JavaScript libraries:
//   node adapter.js three|gl-matrix|babylonjs|playcanvas|cannon-es|cannon-es-compose
//   node adapter.js three-quaternion|babylonjs-quaternion|playcanvas-quaternion|cannon-es-quaternion
// Request:  compose <seq> <n> values... | decompose <seq> <n> values... (the libraries' matrix paths)
//           from_quaternion <seq> <n> values... | to_quaternion ... (their quaternion paths, (x, y, z, w))
// Response: ok <n> row row ...   (a row is its numbers, or one "!message" token)
// Matrices travel row-major as eulerlab's R (active, column vectors: v' = R v).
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

// angles of a Tait-Bryan sequence by axis: byAxis("YZX", [a1, a2, a3]) = { X: a3, Y: a1, Z: a2 }
function byAxis(seq, a) {
  const v = { X: 0, Y: 0, Z: 0 };
  for (let i = 0; i < 3; i++) v[seq[i].toUpperCase()] = a[i];
  return v;
}

function only(seqs, seq) {
  if (!seqs.includes(seq)) throw new Error(lib + " maps only " + seqs.join(",") + ", not " + seq);
}

// Shepperd's method: the quaternion (x, y, z, w) of a row-major rotation matrix r, from the
// largest of w, x, y, z. Used only where the library has no matrix-to-quaternion function, so the
// library never sees a matrix: what no rotation represents (a non-finite entry, det <= 0, or
// columns off orthonormal by more than 1e-6) becomes NaN rather than an answer of the adapter's.
function quatFromMatrix(r) {
  const det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6])
    + r[2] * (r[3] * r[7] - r[4] * r[6]);
  let off = 0;
  for (let i = 0; i < 3; i++) {
    for (let j = 0; j < 3; j++) {
      const dot = r[i] * r[j] + r[3 + i] * r[3 + j] + r[6 + i] * r[6 + j];
      off = Math.max(off, Math.abs(dot - (i === j ? 1 : 0)));
    }
  }
  if (!(det > 0 && off <= 1e-6)) return [NaN, NaN, NaN, NaN]; // also false for NaN
  const t = r[0] + r[4] + r[8];
  let s;
  if (t >= r[0] && t >= r[4] && t >= r[8]) {
    s = 2 * Math.sqrt(1 + t);
    return [(r[7] - r[5]) / s, (r[2] - r[6]) / s, (r[3] - r[1]) / s, s / 4];
  }
  if (r[0] >= r[4] && r[0] >= r[8]) {
    s = 2 * Math.sqrt(1 + r[0] - r[4] - r[8]);
    return [s / 4, (r[1] + r[3]) / s, (r[2] + r[6]) / s, (r[7] - r[5]) / s];
  }
  if (r[4] >= r[8]) {
    s = 2 * Math.sqrt(1 + r[4] - r[0] - r[8]);
    return [(r[1] + r[3]) / s, s / 4, (r[5] + r[7]) / s, (r[2] - r[6]) / s];
  }
  s = 2 * Math.sqrt(1 + r[8] - r[0] - r[4]);
  return [(r[2] + r[6]) / s, (r[5] + r[7]) / s, s / 4, (r[3] - r[1]) / s];
}

// The libraries' own quaternion <-> Euler functions (protocol version 2), quaternions as (x, y, z, w),
// the order of every constructor below: the paths most code calls, without a matrix of eulerlab's.
async function loadQuaternions(name) {
  if (name === "three") {
    const THREE = require("three");
    return {
      from_quaternion(seq, q) {
        const e = new THREE.Euler().setFromQuaternion(new THREE.Quaternion(q[0], q[1], q[2], q[3]), seq);
        const v = { X: e.x, Y: e.y, Z: e.z };
        return [v[seq[0]], v[seq[1]], v[seq[2]]];
      },
      to_quaternion(seq, a) {
        const v = byAxis(seq, a);
        const q = new THREE.Quaternion().setFromEuler(new THREE.Euler(v.X, v.Y, v.Z, seq));
        return [q.x, q.y, q.z, q.w];
      },
    };
  }
  if (name === "babylonjs") {
    const { Quaternion, Vector3 } = await import("@babylonjs/core/Maths/math.vector.js");
    const seqs = ["YXZ", "zxz"];
    return {
      from_quaternion(seq, q) {
        only(seqs, seq);
        const quat = new Quaternion(q[0], q[1], q[2], q[3]);
        if (seq === "YXZ") {
          const e = quat.toEulerAngles();
          return [e.y, e.x, e.z];
        }
        const e = quat.toAlphaBetaGammaToRef(new Vector3());
        return [e.x, e.y, e.z];
      },
      to_quaternion(seq, a) {
        only(seqs, seq);
        const q = seq === "YXZ" ? Quaternion.RotationYawPitchRoll(a[0], a[1], a[2])
          : Quaternion.RotationAlphaBetaGamma(a[0], a[1], a[2]);
        return [q.x, q.y, q.z, q.w];
      },
    };
  }
  if (name === "playcanvas") {
    const pc = await import("playcanvas");
    const seqs = ["xyz", "XYZ"];
    return {
      from_quaternion(seq, q) {
        only(seqs, seq);
        const e = new pc.Quat(q[0], q[1], q[2], q[3]).getEulerAngles();
        return [e.x, e.y, e.z];
      },
      to_quaternion(seq, a) {
        only(seqs, seq);
        const q = new pc.Quat().setFromEulerAngles(a[0], a[1], a[2]);
        return [q.x, q.y, q.z, q.w];
      },
    };
  }
  if (name === "cannon-es") {
    const CANNON = require("cannon-es");
    return {
      from_quaternion(seq, q) {
        only(["YZX"], seq);
        const e = new CANNON.Vec3();
        new CANNON.Quaternion(q[0], q[1], q[2], q[3]).toEuler(e, "YZX");
        return [e.y, e.z, e.x];
      },
      to_quaternion(seq, a) {
        only(["YZX"], seq);
        const v = byAxis(seq, a);
        const q = new CANNON.Quaternion().setFromEuler(v.X, v.Y, v.Z, seq);
        return [q.x, q.y, q.z, q.w];
      },
    };
  }
  return null;
}

async function load() {
  if (lib.endsWith("-quaternion")) {
    const impl = await loadQuaternions(lib.slice(0, -"-quaternion".length));
    if (impl) return impl;
  }
  if (lib === "three") {
    const THREE = require("three");
    // three's Euler(x, y, z, order) with order "ZYX" is R = Rz(z) Ry(y) Rx(x): eulerlab's intrinsic
    // "ZYX" with the angles in sequence order; only the six Tait-Bryan orders exist.
    return {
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
  }
  if (lib === "gl-matrix") {
    const { quat, mat3 } = require("gl-matrix");
    // quat.fromEuler(out, x, y, z, order) takes degrees and an order string; compose only (the
    // library has no Euler getter). Default Float32Array storage, as users get it.
    return {
      compose(seq, a) {
        const v = { x: 0, y: 0, z: 0 };
        for (let i = 0; i < 3; i++) v[seq[i].toLowerCase()] = a[i];
        const q = quat.fromEuler(quat.create(), v.x, v.y, v.z, seq.toLowerCase());
        const m = mat3.fromQuat(mat3.create(), q); // column-major
        return [m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]].map(Number);
      },
    };
  }
  if (lib === "babylonjs") {
    // ES modules: imported from their files, as Babylon's tree-shaking guide does.
    const { Logger } = await import("@babylonjs/core/Misc/logger.js");
    const { NullEngine } = await import("@babylonjs/core/Engines/nullEngine.js");
    const { Matrix, Quaternion, Vector3 } = await import("@babylonjs/core/Maths/math.vector.js");
    Logger.LogLevels = Logger.NoneLogLevel; // the engine's banner would land on stdout
    // Matrices are Float32Array unless an engine asks for useHighPrecisionMatrix (its documented
    // option); the Euler functions themselves work on the quaternion's float64 numbers.
    new NullEngine({ useHighPrecisionMatrix: true });
    // Babylon stores M row-major and multiplies row vectors (v' = v M, left-handed axes), so its
    // array m holds eulerlab's R column by column: R[r][c] = m[4c + r]. Handedness changes the
    // picture, not these numbers (Babylon's RotationX(a) is eulerlab's R_x(a)).
    const toR = (mat) => {
      const m = mat.m;
      return [m[0], m[4], m[8], m[1], m[5], m[9], m[2], m[6], m[10]];
    };
    const fromR = (r) => Matrix.FromValues(r[0], r[3], r[6], 0, r[1], r[4], r[7], 0, r[2], r[5], r[8], 0, 0, 0, 0, 1);
    // "YXZ": RotationYawPitchRoll(yaw, pitch, roll) = Ry(yaw) Rx(pitch) Rz(roll) (yaw, pitch, roll
    // "applied in the order yaw, pitch, roll using local axes"); toEulerAngles gives (x: pitch,
    // y: yaw, z: roll). "zxz": RotationAlphaBetaGamma(alpha, beta, gamma) ("z-x-z orientation") is
    // Rz(gamma) Rx(beta) Rz(alpha), world axes in argument order; toAlphaBetaGammaToRef inverts it.
    const seqs = ["YXZ", "zxz"];
    return {
      compose(seq, a) {
        only(seqs, seq);
        const q = seq === "YXZ" ? Quaternion.RotationYawPitchRoll(a[0], a[1], a[2])
          : Quaternion.RotationAlphaBetaGamma(a[0], a[1], a[2]);
        return toR(q.toRotationMatrix(new Matrix()));
      },
      decompose(seq, r) {
        only(seqs, seq);
        const q = Quaternion.FromRotationMatrix(fromR(r));
        if (seq === "YXZ") {
          const e = q.toEulerAngles();
          return [e.y, e.x, e.z];
        }
        const e = q.toAlphaBetaGammaToRef(new Vector3());
        return [e.x, e.y, e.z];
      },
    };
  }
  if (lib === "playcanvas") {
    const pc = await import("playcanvas");
    // Quat.setFromEulerAngles(ex, ey, ez) takes degrees about X, Y, Z; getEulerAngles returns
    // them. Its documentation says "intrinsic XYZ", but it computes q = qz qy qx, R = Rz Ry Rx:
    // extrinsic "xyz" with the angles in argument order (docs/LIBRARIES.md). "XYZ" is accepted too
    // (same calls) so the documented declaration can be checked. Matrices are column-major
    // (data[3c + r] = R[r][c]); their public `data` is a Float32Array by default, given float64
    // storage here so that the quaternion path is what is measured.
    const seqs = ["xyz", "XYZ"];
    return {
      compose(seq, a) {
        only(seqs, seq);
        const q = new pc.Quat().setFromEulerAngles(a[0], a[1], a[2]);
        const m = new pc.Mat3();
        m.data = new Float64Array(9);
        const d = m.setFromQuat(q).data;
        return [d[0], d[3], d[6], d[1], d[4], d[7], d[2], d[5], d[8]];
      },
      decompose(seq, r) {
        only(seqs, seq);
        const m = new pc.Mat4();
        m.data = Float64Array.from([r[0], r[3], r[6], 0, r[1], r[4], r[7], 0, r[2], r[5], r[8], 0, 0, 0, 0, 1]);
        const e = new pc.Quat().setFromMat4(m).getEulerAngles();
        return [e.x, e.y, e.z];
      },
    };
  }
  if (lib === "cannon-es" || lib === "cannon-es-compose") {
    const CANNON = require("cannon-es");
    // setFromEuler(x, y, z, order) takes the angles about X, Y, Z; order "XYZ" is
    // R = Rx(x) Ry(y) Rz(z), and so on for its six orders. toEuler(target) has only "YZX"
    // (heading about Y, attitude about Z, bank about X: R = Ry Rz Rx) and throws for the rest, so
    // "cannon-es" offers YZX both ways and "cannon-es-compose" the six orders, compose only.
    // Mat3.elements is row-major (e[3r + c] = R[r][c]). cannon-es has no matrix-to-quaternion
    // function: decompose converts the matrix with quatFromMatrix above, then the library's
    // normalize() and toEuler().
    const orders = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"];
    const impl = {
      compose(seq, a) {
        only(orders, seq);
        const v = byAxis(seq, a);
        const q = new CANNON.Quaternion().setFromEuler(v.X, v.Y, v.Z, seq);
        return new CANNON.Mat3().setRotationFromQuaternion(q).elements.slice();
      },
    };
    if (lib === "cannon-es") {
      impl.decompose = (seq, r) => {
        only(["YZX"], seq);
        const q = new CANNON.Quaternion(...quatFromMatrix(r)).normalize();
        const e = new CANNON.Vec3();
        q.toEuler(e, "YZX");
        return [e.y, e.z, e.x];
      };
    }
    return impl;
  }
  process.stderr.write("usage: node adapter.js three|gl-matrix|babylonjs|playcanvas|cannon-es|cannon-es-compose\n");
  process.exit(2);
}

function serve(impl) {
  const rl = readline.createInterface({ input: process.stdin });
  rl.on("line", (line) => {
    const t = line.trim().split(/\s+/);
    const op = t[0], seq = t[1], n = parseInt(t[2], 10);
    const width = op === "decompose" ? 9 : op === "from_quaternion" ? 4 : seq.length;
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
  rl.on("close", () => process.exit(0)); // an engine's timers must not outlive stdin
}

load().then(serve, (e) => {
  process.stderr.write(String(e && e.stack ? e.stack : e) + "\n");
  process.exit(1);
});
