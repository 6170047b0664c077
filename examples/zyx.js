// A whole eulerlab target in JavaScript: yaw-pitch-roll (intrinsic ZYX) by the textbook formulas,
// speaking the line protocol of docs/PROTOCOL.md. `eulerlab check exec:'node examples/zyx.js' --seq ZYX`
// finds what asin costs near the lock (and that NaN input gives finite angles).
"use strict";
const rl = require("readline").createInterface({ input: process.stdin });

function compose([a, b, c]) {
  const [c1, s1, c2, s2, c3, s3] = [Math.cos(a), Math.sin(a), Math.cos(b), Math.sin(b), Math.cos(c), Math.sin(c)];
  return [c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3,
          s1 * c2, s1 * s2 * s3 + c1 * c3, s1 * s2 * c3 - c1 * s3,
          -s2, c2 * s3, c2 * c3];
}

function decompose(r) {
  const pitch = Math.asin(Math.max(-1, Math.min(1, -r[6])));
  return [Math.atan2(r[3], r[0]), pitch, Math.atan2(r[7], r[8])];
}

rl.on("line", (line) => {
  const t = line.trim().split(/\s+/);
  const op = t[0], n = parseInt(t[2], 10), width = op === "compose" ? 3 : 9;
  const out = ["ok", String(n)];
  for (let i = 0; i < n; i++) {
    const row = t.slice(3 + i * width, 3 + (i + 1) * width).map(Number);
    out.push((op === "compose" ? compose(row) : decompose(row)).map(String).join(" "));
  }
  console.log(out.join(" "));
});
