// eulerlab template (C++): a program that speaks eulerlab's line protocol on stdin/stdout.
//
// It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
// Fill in compose and decompose in the first marked region below and, if you have them, the
// quaternion functions in the second (optional); everything else is the protocol.
//
//   build:  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build
//   check:  eulerlab check exec:'./build/eulerlab-adapter' --seq {{SEQ}}
//
// Protocol (one request line in, one response line out, flushed):
//   compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//   decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//   from_quaternion <seq> <n> q1 q2 q3 q4 ... n rows of 4 components, in kQuaternionLayout
//   to_quaternion <seq> <n> a11 a12 a13 ...   n rows of 3 angles
//   -> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
// Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.
#include <array>
#include <charconv>
#include <functional>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

using Angles = std::array<double, 3>;
using Matrix = std::array<double, 9>;  // row-major: r[3 * i + j] is R_ij
using Quaternion = std::array<double, 4>;  // the 4 components, in the order kQuaternionLayout names

// Refuse a row (bad input: NaN, a reflection, ...): eulerlab counts a refusal as the right answer
// to bad input (a ValueError) and as a failure on valid input. Any other exception is a bug: it
// ends the program, which eulerlab reports as a crash on that row.
[[noreturn]] static void refuse(const std::string& message) { throw std::invalid_argument(message); }

// ==== eulerlab: your implementation below ====
// compose: 3 angles of {{SEQ}} in argument order (radians) -> R, row-major.
// decompose: R, row-major -> 3 angles (canonical box: {{RANGES}}).
static Matrix compose(const Angles& a) {
  (void)a;
  refuse("not implemented");
}

static Angles decompose(const Matrix& r) {
  (void)r;
  refuse("not implemented");
}
// ==== eulerlab: end of your implementation ====

// ==== eulerlab: your quaternion functions below (optional) ====
// from_quaternion: q, 4 components in kQuaternionLayout -> 3 angles (canonical box as for decompose).
// to_quaternion: 3 angles of {{SEQ}} (radians) -> q, 4 components in kQuaternionLayout (either sign).
// Hamilton quaternions (v -> q v q*); a q that is not unit stands for q / |q|.
// Offer them by naming their component order: kQuaternionLayout = "wxyz" (w first) or "xyzw" (w last);
// "" offers neither. With quaternion functions only, set kMatrices = false (compose and decompose are
// then not offered; a program with only quaternion functions is a complete target).
constexpr std::string_view kQuaternionLayout = "";
constexpr bool kMatrices = true;

static Angles from_quaternion(const Quaternion& q) {
  (void)q;
  refuse("not implemented");
}

static Quaternion to_quaternion(const Angles& a) {
  (void)a;
  refuse("not implemented");
}
// ==== eulerlab: end of your quaternion functions ====

namespace {

constexpr const char* kSeq = "{{SEQ}}";

template <size_t N>
std::array<double, N> first(const std::vector<double>& v) {
  std::array<double, N> a{};
  for (size_t k = 0; k < N; k++) a[k] = v[k];
  return a;
}

template <size_t N>
std::vector<double> values(const std::array<double, N>& a) {
  return std::vector<double>(a.begin(), a.end());
}

// One request kind the program answers.
struct Op {
  std::string name;
  size_t per_row;  // the number of values in a row; 0: one per axis of the request's sequence
  std::function<std::vector<double>(const std::vector<double>&)> call;
};

// The request kinds, in the hello's order.
std::vector<Op> offered() {
  std::vector<Op> ops;
  if (kMatrices) {
    ops.push_back({"compose", 0, [](const std::vector<double>& v) { return values(compose(first<3>(v))); }});
    ops.push_back({"decompose", 9, [](const std::vector<double>& v) { return values(decompose(first<9>(v))); }});
  }
  if (!kQuaternionLayout.empty()) {
    ops.push_back({"from_quaternion", 4,
                   [](const std::vector<double>& v) { return values(from_quaternion(first<4>(v))); }});
    ops.push_back({"to_quaternion", 0,
                   [](const std::vector<double>& v) { return values(to_quaternion(first<3>(v))); }});
  }
  return ops;
}

const std::vector<Op> kOps = offered();

std::string op_names(const std::string& separator) {
  std::string names;
  for (const Op& op : kOps) names += (names.empty() ? "" : separator) + op.name;
  return names;
}

void put_number(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "NaN";
  } else if (std::isinf(x)) {
    out += x > 0 ? "Infinity" : "-Infinity";
  } else {
    char buf[32];
    auto res = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back as x
    out.append(buf, res.ptr);
  }
}

bool parse_number(std::string_view tok, double& x) {
  if (tok == "NaN" || tok == "nan") {
    x = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (tok == "Infinity" || tok == "inf") {
    x = std::numeric_limits<double>::infinity();
    return true;
  }
  if (tok == "-Infinity" || tok == "-inf") {
    x = -std::numeric_limits<double>::infinity();
    return true;
  }
  auto res = std::from_chars(tok.data(), tok.data() + tok.size(), x);
  return res.ec == std::errc() && res.ptr == tok.data() + tok.size();
}

void put_refusal(std::string& out, const std::string& message) {
  out += '!';
  for (char c : message) out += (c == ' ' || c == '\t' || c == '\n' || c == '\r') ? '_' : c;
  if (message.empty()) out += "refused";
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> toks;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) i++;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') j++;
    if (j > i) toks.push_back(line.substr(i, j - i));
    i = j;
  }
  return toks;
}

// The response to one request line ("error ..." for a malformed request).
std::string answer(std::string_view line) {
  auto toks = split(line);
  const Op* op = nullptr;
  for (const Op& o : kOps)
    if (toks.size() >= 3 && toks[0] == o.name) op = &o;
  if (op == nullptr) return "error expected '" + op_names("|") + " <seq> <n> values...'";
  std::string seq(toks[1]);
  size_t n = 0;
  auto res = std::from_chars(toks[2].data(), toks[2].data() + toks[2].size(), n);
  size_t width = op->per_row ? op->per_row : seq.size();
  if (res.ec != std::errc() || toks.size() != 3 + n * width)
    return "error expected " + std::to_string(n * width) + " numbers after 'n'";
  std::string out = "ok " + std::to_string(n);
  for (size_t row = 0; row < n; row++) {
    out += ' ';
    std::vector<double> v(width);
    bool parsed = true;
    for (size_t k = 0; k < width; k++) parsed = parsed && parse_number(toks[3 + row * width + k], v[k]);
    if (!parsed) {
      put_refusal(out, "unreadable number");
      continue;
    }
    if (seq != kSeq) {
      put_refusal(out, std::string("this program implements ") + kSeq + ", not " + seq);
      continue;
    }
    try {
      std::vector<double> result = op->call(v);
      for (size_t k = 0; k < result.size(); k++) {
        if (k) out += ' ';
        put_number(out, result[k]);
      }
    } catch (const std::invalid_argument& e) {
      put_refusal(out, e.what());
    }
  }
  return out;
}

}  // namespace

int main() {
  std::ios::sync_with_stdio(false);
  std::string layout = kQuaternionLayout.empty() ? "" : " quaternion_layout=" + std::string(kQuaternionLayout);
  std::cout << "hello eulerlab-protocol 2 name=eulerlab-cpp-template version=0.2.0 conventions=" << kSeq
            << " ops=" << op_names(",") << layout << " degrees=0 batch=0" << std::endl;
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::cout << answer(line) << std::endl;  // std::endl flushes: eulerlab waits for each line
  }
  return 0;
}
