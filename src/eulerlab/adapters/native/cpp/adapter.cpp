// eulerlab line-protocol adapter for C++ libraries:
//   adapter eigen|eigen-unsupported|glm|eigen-quaternion|glm-quaternion
// Request:  compose <seq> <n> values... | decompose <seq> <n> values...
//           from_quaternion <seq> <n> values... | to_quaternion ... (the quaternion paths, (x, y, z, w))
// Response: ok <n> row row ...   (a row is its numbers, or one "!message" token)
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <unsupported/Eigen/EulerAngles>

#define GLM_ENABLE_EXPERIMENTAL
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/euler_angles.hpp>

using Row = std::vector<double>;
using Op = std::function<Row(const Row&)>;

static int axis_index(char c) { return c == 'X' ? 0 : (c == 'Y' ? 1 : 2); }

static Eigen::Matrix3d to_eigen(const Row& v) {
  Eigen::Matrix3d m;
  m << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  return m;
}

static Row from_eigen(const Eigen::Matrix3d& m) {
  Row r;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) r.push_back(m(i, j));
  return r;
}

// Eigen core: compose as a product of AngleAxis (intrinsic), decompose with eulerAngles(i, j, k).
static Row eigen_op(const std::string& op, const std::string& seq, const Row& v) {
  int a[3] = {axis_index(seq[0]), axis_index(seq[1]), axis_index(seq[2])};
  if (op == "compose") {
    Eigen::Matrix3d m = (Eigen::AngleAxisd(v[0], Eigen::Vector3d::Unit(a[0])) *
                         Eigen::AngleAxisd(v[1], Eigen::Vector3d::Unit(a[1])) *
                         Eigen::AngleAxisd(v[2], Eigen::Vector3d::Unit(a[2]))).toRotationMatrix();
    return from_eigen(m);
  }
  Eigen::Vector3d e = to_eigen(v).eulerAngles(a[0], a[1], a[2]);
  return {e[0], e[1], e[2]};
}

// Eigen's quaternion path: a Quaterniond has no Euler function of its own, so code reads its angles
// through toRotationMatrix().eulerAngles(i, j, k) (which assumes a unit quaternion), and builds one
// from a product of AngleAxis.
static Row eigen_quaternion_op(const std::string& op, const std::string& seq, const Row& v) {
  int a[3] = {axis_index(seq[0]), axis_index(seq[1]), axis_index(seq[2])};
  if (op == "from_quaternion") {
    Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);  // (w, x, y, z)
    Eigen::Vector3d e = q.toRotationMatrix().eulerAngles(a[0], a[1], a[2]);
    return {e[0], e[1], e[2]};
  }
  if (op != "to_quaternion") throw std::runtime_error("eigen-quaternion has no " + op);
  Eigen::Quaterniond q(Eigen::AngleAxisd(v[0], Eigen::Vector3d::Unit(a[0])) *
                       Eigen::AngleAxisd(v[1], Eigen::Vector3d::Unit(a[1])) *
                       Eigen::AngleAxisd(v[2], Eigen::Vector3d::Unit(a[2])));
  return {q.x(), q.y(), q.z(), q.w()};
}

// glm's quaternion path: glm::eulerAngles(q) = (pitch, yaw, roll), the angles about x, y and z of
// quat(vec3(x, y, z)) = q_z q_y q_x: extrinsic xyz, the angles in that order.
static Row glm_quaternion_op(const std::string& op, const std::string& seq, const Row& v) {
  if (seq != "xyz") throw std::runtime_error("glm's quaternions have eulerAngles for xyz only, not " + seq);
  if (op == "from_quaternion") {
    glm::dvec3 e = glm::eulerAngles(glm::dquat(v[3], v[0], v[1], v[2]));  // dquat(w, x, y, z)
    return {e.x, e.y, e.z};
  }
  if (op != "to_quaternion") throw std::runtime_error("glm-quaternion has no " + op);
  glm::dquat q(glm::dvec3(v[0], v[1], v[2]));
  return {q.x, q.y, q.z, q.w};
}

template <class System>
static Row unsupported_op(const std::string& op, const Row& v) {
  using EA = Eigen::EulerAngles<double, System>;
  if (op == "compose") return from_eigen(EA(v[0], v[1], v[2]).toRotationMatrix());
  EA e(to_eigen(v));
  return {e.alpha(), e.beta(), e.gamma()};
}

static Row eigen_unsupported_op(const std::string& op, const std::string& seq, const Row& v) {
  using namespace Eigen;
  static const std::map<std::string, std::function<Row(const std::string&, const Row&)>> table = {
      {"XYZ", unsupported_op<EulerSystemXYZ>}, {"XZY", unsupported_op<EulerSystemXZY>},
      {"YXZ", unsupported_op<EulerSystemYXZ>}, {"YZX", unsupported_op<EulerSystemYZX>},
      {"ZXY", unsupported_op<EulerSystemZXY>}, {"ZYX", unsupported_op<EulerSystemZYX>},
      {"XYX", unsupported_op<EulerSystemXYX>}, {"XZX", unsupported_op<EulerSystemXZX>},
      {"YXY", unsupported_op<EulerSystemYXY>}, {"YZY", unsupported_op<EulerSystemYZY>},
      {"ZXZ", unsupported_op<EulerSystemZXZ>}, {"ZYZ", unsupported_op<EulerSystemZYZ>}};
  auto it = table.find(seq);
  if (it == table.end()) throw std::runtime_error("unknown sequence " + seq);
  return it->second(op, v);
}

// glm: eulerAngleXYZ(t1, t2, t3) and extractEulerAngleXYZ(M, t1, t2, t3), in double precision.
#define GLM_PAIR(S) {#S, {[](double a, double b, double c) { return glm::eulerAngle##S(a, b, c); }, \
                          [](const glm::dmat4& m, double& a, double& b, double& c) { glm::extractEulerAngle##S(m, a, b, c); }}}

static Row glm_op(const std::string& op, const std::string& seq, const Row& v) {
  using Make = std::function<glm::dmat4(double, double, double)>;
  using Extract = std::function<void(const glm::dmat4&, double&, double&, double&)>;
  static const std::map<std::string, std::pair<Make, Extract>> table = {
      GLM_PAIR(XYZ), GLM_PAIR(XZY), GLM_PAIR(YXZ), GLM_PAIR(YZX), GLM_PAIR(ZXY), GLM_PAIR(ZYX),
      GLM_PAIR(XYX), GLM_PAIR(XZX), GLM_PAIR(YXY), GLM_PAIR(YZY), GLM_PAIR(ZXZ), GLM_PAIR(ZYZ)};
  auto it = table.find(seq);
  if (it == table.end()) throw std::runtime_error("unknown sequence " + seq);
  if (op == "compose") {
    glm::dmat4 m = it->second.first(v[0], v[1], v[2]);
    Row r;
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) r.push_back(m[j][i]);  // glm is column-major: m[column][row]
    return r;
  }
  glm::dmat4 m(1.0);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) m[j][i] = v[3 * i + j];
  double a, b, c;
  it->second.second(m, a, b, c);
  return {a, b, c};
}

static std::string fmt(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "Infinity" : "-Infinity";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

int main(int argc, char** argv) {
  std::string lib = argc > 1 ? argv[1] : "";
  std::function<Row(const std::string&, const std::string&, const Row&)> f;
  if (lib == "eigen") f = eigen_op;
  else if (lib == "eigen-unsupported") f = eigen_unsupported_op;
  else if (lib == "glm") f = glm_op;
  else if (lib == "eigen-quaternion") f = eigen_quaternion_op;
  else if (lib == "glm-quaternion") f = glm_quaternion_op;
  else {
    std::cerr << "usage: adapter eigen|eigen-unsupported|glm|eigen-quaternion|glm-quaternion\n";
    return 2;
  }
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string op, seq;
    size_t n = 0;
    in >> op >> seq >> n;
    size_t width = op == "compose" || op == "to_quaternion" ? seq.size() : op == "from_quaternion" ? 4 : 9;
    std::string out = "ok " + std::to_string(n);
    for (size_t i = 0; i < n; i++) {
      Row row(width);
      for (auto& x : row) {
        std::string tok;
        in >> tok;
        x = std::strtod(tok.c_str(), nullptr);
      }
      try {
        for (double x : f(op, seq, row)) out += " " + fmt(x);
      } catch (const std::exception& e) {
        std::string msg = e.what();
        for (auto& ch : msg) if (ch == ' ') ch = '_';
        out += " !" + msg;
      }
    }
    std::cout << out << std::endl;
  }
}
