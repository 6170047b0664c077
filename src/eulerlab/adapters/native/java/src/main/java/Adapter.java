// eulerlab line-protocol adapter for Java libraries: java -cp ... Adapter joml|commons-math|joml-quaternion
// Request:  compose <seq> <n> values... | decompose <seq> <n> values...
//           from_quaternion <seq> <n> values... | to_quaternion ... (the quaternion path, (x, y, z, w))
// Response: ok <n> row row ...   (a row is its numbers, or one "!message" token)
import java.io.BufferedReader;
import java.io.InputStreamReader;
import java.io.PrintStream;

import org.apache.commons.math3.geometry.euclidean.threed.Rotation;
import org.apache.commons.math3.geometry.euclidean.threed.RotationConvention;
import org.apache.commons.math3.geometry.euclidean.threed.RotationOrder;
import org.joml.Matrix3d;
import org.joml.Quaterniond;
import org.joml.Vector3d;

public final class Adapter {
  interface Op { double[] apply(String op, String seq, double[] v) throws Exception; }

  // JOML: rotateXYZ(x, y, z) = Rx Ry Rz, rotateZYX(z, y, x) = Rz Ry Rx, rotateYXZ(y, x, z) = Ry Rx Rz,
  // with getEulerAnglesXYZ/ZYX/YXZ returning (x, y, z): eulerlab's intrinsic XYZ, ZYX, YXZ.
  static double[] joml(String op, String seq, double[] v) {
    if (op.equals("compose")) {
      Matrix3d m = new Matrix3d();
      switch (seq) {
        case "XYZ": m.rotateXYZ(v[0], v[1], v[2]); break;
        case "ZYX": m.rotateZYX(v[0], v[1], v[2]); break;
        case "YXZ": m.rotateYXZ(v[0], v[1], v[2]); break;
        default: throw new IllegalArgumentException("unknown sequence " + seq);
      }
      double[] r = new double[9];
      for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) r[3 * i + j] = m.get(j, i);  // get(column, row)
      return r;
    }
    Matrix3d m = new Matrix3d();
    for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) m.set(j, i, v[3 * i + j]);
    Vector3d e = new Vector3d();
    switch (seq) {
      case "XYZ": m.getEulerAnglesXYZ(e); return new double[] {e.x, e.y, e.z};
      case "ZYX": m.getEulerAnglesZYX(e); return new double[] {e.z, e.y, e.x};
      case "YXZ": m.getEulerAnglesYXZ(e); return new double[] {e.y, e.x, e.z};
      default: throw new IllegalArgumentException("unknown sequence " + seq);
    }
  }

  // JOML's quaternion path: Quaterniond(x, y, z, w).getEulerAnglesXYZ/ZYX/YXZ, and rotationXYZ(x, y, z) =
  // q_x q_y q_z, rotationZYX(z, y, x), rotationYXZ(y, x, z): the same conventions as its matrices.
  static double[] jomlQuaternion(String op, String seq, double[] v) {
    if (op.equals("to_quaternion")) {
      Quaterniond q = new Quaterniond();
      switch (seq) {
        case "XYZ": q.rotationXYZ(v[0], v[1], v[2]); break;
        case "ZYX": q.rotationZYX(v[0], v[1], v[2]); break;
        case "YXZ": q.rotationYXZ(v[0], v[1], v[2]); break;
        default: throw new IllegalArgumentException("unknown sequence " + seq);
      }
      return new double[] {q.x, q.y, q.z, q.w};
    }
    if (!op.equals("from_quaternion")) throw new IllegalArgumentException("joml-quaternion has no " + op);
    Quaterniond q = new Quaterniond(v[0], v[1], v[2], v[3]);
    Vector3d e = new Vector3d();
    switch (seq) {
      case "XYZ": q.getEulerAnglesXYZ(e); return new double[] {e.x, e.y, e.z};
      case "ZYX": q.getEulerAnglesZYX(e); return new double[] {e.z, e.y, e.x};
      case "YXZ": q.getEulerAnglesYXZ(e); return new double[] {e.y, e.x, e.z};
      default: throw new IllegalArgumentException("unknown sequence " + seq);
    }
  }

  // commons-math3: Rotation(order, VECTOR_OPERATOR, a1, a2, a3) rotates by a1 about the order's first
  // axis, then about the moved axes (its documentation): eulerlab's intrinsic sequence; getAngles(order, ...).
  static double[] commons(String op, String seq, double[] v) throws ReflectiveOperationException {
    RotationOrder order = (RotationOrder) RotationOrder.class.getField(seq.toUpperCase()).get(null);
    if (op.equals("compose")) {
      double[][] m = new Rotation(order, RotationConvention.VECTOR_OPERATOR, v[0], v[1], v[2]).getMatrix();
      double[] r = new double[9];
      for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) r[3 * i + j] = m[i][j];
      return r;
    }
    double[][] m = new double[3][3];
    for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) m[i][j] = v[3 * i + j];
    return new Rotation(m, 1e-10).getAngles(order, RotationConvention.VECTOR_OPERATOR);
  }

  static String fmt(double x) {
    if (Double.isNaN(x)) return "NaN";
    if (Double.isInfinite(x)) return x > 0 ? "Infinity" : "-Infinity";
    return Double.toString(x);
  }

  public static void main(String[] args) throws Exception {
    String lib = args.length > 0 ? args[0] : "";
    Op f;
    if (lib.equals("joml")) f = Adapter::joml;
    else if (lib.equals("commons-math")) f = Adapter::commons;
    else if (lib.equals("joml-quaternion")) f = Adapter::jomlQuaternion;
    else { System.err.println("usage: Adapter joml|commons-math|joml-quaternion"); System.exit(2); return; }
    BufferedReader in = new BufferedReader(new InputStreamReader(System.in));
    PrintStream out = new PrintStream(System.out, false);
    String line;
    while ((line = in.readLine()) != null) {
      String[] t = line.trim().split("\\s+");
      String op = t[0], seq = t[1];
      int n = Integer.parseInt(t[2]);
      int width = op.equals("compose") || op.equals("to_quaternion") ? seq.length()
          : op.equals("from_quaternion") ? 4 : 9;
      StringBuilder sb = new StringBuilder("ok ").append(n);
      for (int i = 0; i < n; i++) {
        double[] row = new double[width];
        for (int k = 0; k < width; k++) row[k] = Double.parseDouble(t[3 + i * width + k]);
        try {
          for (double x : f.apply(op, seq, row)) sb.append(' ').append(fmt(x));
        } catch (Exception e) {
          sb.append(" !").append((e.getClass().getSimpleName() + ":" + e.getMessage()).replaceAll("\\s+", "_"));
        }
      }
      out.println(sb);
      out.flush();
    }
  }
}
