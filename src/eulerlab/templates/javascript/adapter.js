#!/usr/bin/env node
// eulerlab template (JavaScript): a program that speaks eulerlab's line protocol on stdin/stdout.
//
// It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
// Fill in compose and decompose in the first marked region below and, if you have them, the
// quaternion functions in the second (optional); everything else is the protocol.
//
//   build:  nothing to build (no dependencies)
//   check:  eulerlab check exec:'node adapter.js' --seq {{SEQ}}
//
// Protocol (one request line in, one response line out, flushed):
//   compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//   decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//   from_quaternion <seq> <n> q1 q2 q3 q4 ... n rows of 4 components, in QUATERNION_LAYOUT
//   to_quaternion <seq> <n> a11 a12 a13 ...   n rows of 3 angles
//   -> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
// Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.
"use strict";

/**
 * Refuse a row (bad input: NaN, a reflection, ...): eulerlab counts a refusal as the right answer
 * to bad input (a ValueError) and as a failure on valid input. Any other exception is a bug: it
 * ends the program, which eulerlab reports as a crash on that row.
 * @param {string} message
 */
function refuse(message) {
  throw new RangeError(message);
}

// ==== eulerlab: your implementation below ====
// compose: 3 angles of {{SEQ}} in argument order (radians) -> R, 9 numbers row-major (r[3 * i + j] = R_ij).
// decompose: R, 9 numbers row-major -> 3 angles (canonical box: {{RANGES}}).
/** @param {number[]} a @returns {number[]} */
function compose(a) {
  refuse("not implemented");
}

/** @param {number[]} r @returns {number[]} */
function decompose(r) {
  refuse("not implemented");
}
// ==== eulerlab: end of your implementation ====

// ==== eulerlab: your quaternion functions below (optional) ====
// fromQuaternion: q, 4 components in QUATERNION_LAYOUT -> 3 angles (canonical box as for decompose).
// toQuaternion: 3 angles of {{SEQ}} (radians) -> q, 4 components in QUATERNION_LAYOUT (either sign).
// Hamilton quaternions (v -> q v q*); a q that is not unit stands for q / |q|.
// Offer them by naming their component order: QUATERNION_LAYOUT = "wxyz" (w first) or "xyzw" (w last);
// "" offers neither. With quaternion functions only, set MATRICES = false (compose and decompose are
// then not offered; a program with only quaternion functions is a complete target).
const QUATERNION_LAYOUT = "";
const MATRICES = true;

/** @param {number[]} q @returns {number[]} */
function fromQuaternion(q) {
  refuse("not implemented");
}

/** @param {number[]} a @returns {number[]} */
function toQuaternion(a) {
  refuse("not implemented");
}
// ==== eulerlab: end of your quaternion functions ====

const SEQ = "{{SEQ}}";
// request kind -> [the function, the number of values in a row; 0: one per axis of the request's sequence]
const OPS = new Map();
if (MATRICES) {
  OPS.set("compose", [compose, 0]);
  OPS.set("decompose", [decompose, 9]);
}
if (QUATERNION_LAYOUT) {
  OPS.set("from_quaternion", [fromQuaternion, 4]);
  OPS.set("to_quaternion", [toQuaternion, 0]);
}

function formatNumber(x) {
  if (Number.isNaN(x)) return "NaN";
  if (x === Infinity) return "Infinity";
  if (x === -Infinity) return "-Infinity";
  return Object.is(x, -0) ? "-0" : String(x); // String: the shortest text that reads back as x
}

function parseNumber(tok) {
  const x = Number(tok); // reads NaN, Infinity, -Infinity too
  return Number.isNaN(x) && tok !== "NaN" ? undefined : x;
}

function refusal(message) {
  return "!" + (String(message).replace(/\s/g, "_") || "refused");
}

/** The response to one request line ("error ..." for a malformed request). */
function answer(line) {
  const toks = line.trim().split(/\s+/);
  if (toks.length < 3 || !OPS.has(toks[0])) {
    return `error expected '${[...OPS.keys()].join("|")} <seq> <n> values...'`;
  }
  const [fn, perRow] = OPS.get(toks[0]);
  const seq = toks[1];
  const width = perRow || seq.length;
  const n = /^\d+$/.test(toks[2]) ? Number(toks[2]) : -1;
  if (n < 0 || toks.length !== 3 + n * width) return `error expected <n> and then n rows of ${width} numbers`;
  const out = [`ok ${n}`];
  for (let row = 0; row < n; row++) {
    const values = toks.slice(3 + row * width, 3 + (row + 1) * width).map(parseNumber);
    if (values.some((v) => v === undefined)) {
      out.push(refusal("unreadable number"));
      continue;
    }
    if (seq !== SEQ) {
      out.push(refusal(`this program implements ${SEQ}, not ${seq}`));
      continue;
    }
    try {
      const result = fn(values);
      out.push(result.map(formatNumber).join(" "));
    } catch (e) {
      if (!(e instanceof RangeError)) throw e;
      out.push(refusal(e.message));
    }
  }
  return out.join(" ");
}

function main() {
  const write = (text) => process.stdout.write(text + "\n");
  const layout = QUATERNION_LAYOUT ? ` quaternion_layout=${QUATERNION_LAYOUT}` : "";
  write(`hello eulerlab-protocol 2 name=eulerlab-javascript-template version=0.2.0 conventions=${SEQ} ` +
        `ops=${[...OPS.keys()].join(",")}${layout} degrees=0 batch=0`);
  const lines = require("readline").createInterface({ input: process.stdin, crlfDelay: Infinity });
  lines.on("line", (line) => {
    if (line.trim()) write(answer(line)); // stdout is synchronous on pipes: each line goes out at once
  });
}

main();
