// eulerlab line-protocol adapter for Rust libraries:
//   eulerlab-rust-adapters glam|nalgebra|cgmath|glam-quaternion|nalgebra-quaternion|cgmath-quaternion
// Request:  compose <seq> <n> values... | decompose <seq> <n> values...
//           from_quaternion <seq> <n> values... | to_quaternion ... (the quaternion paths, (x, y, z, w))
// Response: ok <n> row row ...   (a row is its numbers, or one "!message" token; panics are caught)
use std::io::{self, BufRead, Write};
use std::panic;

type Row = Vec<f64>;

fn glam_rot(seq: &str) -> Option<glam::EulerRot> {
    use glam::EulerRot::*;
    // eulerlab upper case = intrinsic = glam's plain variants; lower case = extrinsic = "...Ex"
    Some(match seq {
        "XYZ" => XYZ, "XZY" => XZY, "YXZ" => YXZ, "YZX" => YZX, "ZXY" => ZXY, "ZYX" => ZYX,
        "XYX" => XYX, "XZX" => XZX, "YXY" => YXY, "YZY" => YZY, "ZXZ" => ZXZ, "ZYZ" => ZYZ,
        "xyz" => XYZEx, "xzy" => XZYEx, "yxz" => YXZEx, "yzx" => YZXEx, "zxy" => ZXYEx, "zyx" => ZYXEx,
        "xyx" => XYXEx, "xzx" => XZXEx, "yxy" => YXYEx, "yzy" => YZYEx, "zxz" => ZXZEx, "zyz" => ZYZEx,
        _ => return None,
    })
}

fn glam_op(op: &str, seq: &str, v: &[f64]) -> Result<Row, String> {
    let rot = glam_rot(seq).ok_or("unknown sequence")?;
    if op == "compose" {
        let q = glam::DQuat::from_euler(rot, v[0], v[1], v[2]);
        let m = glam::DMat3::from_quat(q);
        let c = [m.x_axis, m.y_axis, m.z_axis];
        Ok((0..3).flat_map(|r| (0..3).map(move |k| c[k][r])).collect())
    } else {
        let m = glam::DMat3::from_cols_array(&[v[0], v[3], v[6], v[1], v[4], v[7], v[2], v[5], v[8]]);
        let (a, b, c) = glam::DQuat::from_mat3(&m).to_euler(rot);
        Ok(vec![a, b, c])
    }
}

// glam's own quaternion <-> Euler functions: DQuat::from_xyzw(..).to_euler and DQuat::from_euler, the
// quaternion as given (glam normalises nothing: to_euler assumes a unit quaternion)
fn glam_quaternion_op(op: &str, seq: &str, v: &[f64]) -> Result<Row, String> {
    let rot = glam_rot(seq).ok_or("unknown sequence")?;
    if op == "from_quaternion" {
        let (a, b, c) = glam::DQuat::from_xyzw(v[0], v[1], v[2], v[3]).to_euler(rot);
        Ok(vec![a, b, c])
    } else if op == "to_quaternion" {
        let q = glam::DQuat::from_euler(rot, v[0], v[1], v[2]);
        Ok(vec![q.x, q.y, q.z, q.w])
    } else {
        Err(format!("glam-quaternion has no {}", op))
    }
}

fn axis(c: char) -> nalgebra::Unit<nalgebra::Vector3<f64>> {
    match c.to_ascii_lowercase() {
        'x' => nalgebra::Vector3::x_axis(),
        'y' => nalgebra::Vector3::y_axis(),
        _ => nalgebra::Vector3::z_axis(),
    }
}

fn nalgebra_op(op: &str, seq: &str, v: &[f64]) -> Result<Row, String> {
    use nalgebra::{Matrix3, Rotation3};
    let extrinsic = seq.chars().all(|c| c.is_ascii_lowercase());
    let axes: Vec<char> = seq.chars().collect();
    if op == "compose" {
        let r = if seq == "xyz" {
            Rotation3::from_euler_angles(v[0], v[1], v[2]) // roll, pitch, yaw
        } else {
            let e: Vec<Rotation3<f64>> = (0..3).map(|i| Rotation3::from_axis_angle(&axis(axes[i]), v[i])).collect();
            if extrinsic { e[2] * e[1] * e[0] } else { e[0] * e[1] * e[2] }
        };
        let m = r.matrix();
        Ok((0..3).flat_map(|i| (0..3).map(move |j| m[(i, j)])).collect())
    } else {
        let m = Matrix3::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
        let r = Rotation3::from_matrix_unchecked(m);
        if seq == "xyz" {
            let (a, b, c) = r.euler_angles();
            Ok(vec![a, b, c])
        } else {
            let (angles, _observable) = r.euler_angles_ordered([axis(axes[0]), axis(axes[1]), axis(axes[2])], extrinsic);
            Ok(angles.to_vec())
        }
    }
}

// nalgebra's quaternion path: UnitQuaternion::from_quaternion (which normalises) then euler_angles (roll,
// pitch, yaw: extrinsic xyz, its only Euler function on quaternions), and from_euler_angles
fn nalgebra_quaternion_op(op: &str, seq: &str, v: &[f64]) -> Result<Row, String> {
    use nalgebra::{Quaternion, UnitQuaternion};
    if seq != "xyz" {
        return Err("nalgebra's UnitQuaternion has euler_angles for xyz (roll, pitch, yaw) only".to_string());
    }
    if op == "from_quaternion" {
        let (a, b, c) = UnitQuaternion::from_quaternion(Quaternion::new(v[3], v[0], v[1], v[2])).euler_angles();
        Ok(vec![a, b, c])
    } else if op == "to_quaternion" {
        let q = UnitQuaternion::from_euler_angles(v[0], v[1], v[2]);
        Ok(vec![q.i, q.j, q.k, q.w])
    } else {
        Err(format!("nalgebra-quaternion has no {}", op))
    }
}

// cgmath's quaternion path: Euler::from(Quaternion::new(w, x, y, z)) and Quaternion::from(Euler { x, y, z })
fn cgmath_quaternion_op(op: &str, _seq: &str, v: &[f64]) -> Result<Row, String> {
    use cgmath::{Euler, Quaternion, Rad};
    if op == "from_quaternion" {
        let e: Euler<Rad<f64>> = Quaternion::new(v[3], v[0], v[1], v[2]).into();
        Ok(vec![e.x.0, e.y.0, e.z.0])
    } else if op == "to_quaternion" {
        let q: Quaternion<f64> = Euler { x: Rad(v[0]), y: Rad(v[1]), z: Rad(v[2]) }.into();
        Ok(vec![q.v.x, q.v.y, q.v.z, q.s])
    } else {
        Err(format!("cgmath-quaternion has no {}", op))
    }
}

fn cgmath_op(op: &str, _seq: &str, v: &[f64]) -> Result<Row, String> {
    use cgmath::{Euler, Matrix3, Quaternion, Rad};
    if op == "compose" {
        let m: Matrix3<f64> = Euler { x: Rad(v[0]), y: Rad(v[1]), z: Rad(v[2]) }.into();
        let c = [m.x, m.y, m.z];
        Ok((0..3).flat_map(|r| (0..3).map(move |k| c[k][r])).collect())
    } else {
        let m = Matrix3::new(v[0], v[3], v[6], v[1], v[4], v[7], v[2], v[5], v[8]); // column-major
        let e: Euler<Rad<f64>> = Quaternion::from(m).into();
        Ok(vec![e.x.0, e.y.0, e.z.0])
    }
}

fn main() {
    let lib = std::env::args().nth(1).unwrap_or_default();
    let f: fn(&str, &str, &[f64]) -> Result<Row, String> = match lib.as_str() {
        "glam" => glam_op,
        "nalgebra" => nalgebra_op,
        "cgmath" => cgmath_op,
        "glam-quaternion" => glam_quaternion_op,
        "nalgebra-quaternion" => nalgebra_quaternion_op,
        "cgmath-quaternion" => cgmath_quaternion_op,
        _ => {
            eprintln!("usage: eulerlab-rust-adapters glam|nalgebra|cgmath|glam-quaternion|nalgebra-quaternion|\
                       cgmath-quaternion");
            std::process::exit(2);
        }
    };
    panic::set_hook(Box::new(|_| {}));
    let stdin = io::stdin();
    let mut out = io::stdout();
    for line in stdin.lock().lines() {
        let line = match line { Ok(l) => l, Err(_) => break };
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.len() < 3 { continue; }
        let (op, seq) = (t[0], t[1]);
        let n: usize = t[2].parse().unwrap_or(0);
        let width = match op { "compose" | "to_quaternion" => seq.len(), "from_quaternion" => 4, _ => 9 };
        let mut resp = vec![format!("ok {}", n)];
        for i in 0..n {
            let row: Vec<f64> = t[3 + i * width..3 + (i + 1) * width].iter().map(|s| s.parse().unwrap_or(f64::NAN)).collect();
            let (op, seq) = (op.to_string(), seq.to_string());
            match panic::catch_unwind(move || f(&op, &seq, &row)) {
                Ok(Ok(vals)) => resp.push(vals.iter().map(|x| format!("{:?}", x)).collect::<Vec<_>>().join(" ")),
                Ok(Err(e)) => resp.push(format!("!{}", e.replace(' ', "_"))),
                Err(p) => {
                    let msg = p.downcast_ref::<&str>().map(|s| s.to_string())
                        .or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default();
                    resp.push(format!("!panic:_{}", msg.replace(char::is_whitespace, "_")));
                }
            }
        }
        writeln!(out, "{}", resp.join(" ")).ok();
        out.flush().ok();
    }
}
