//! Exact rotations and the memo's angle conventions. Lab axes: x starboard
//! (along the arm shaft), y forward, z up. Yaw is positive bow-to-starboard
//! (a rotation of −yaw about z), pitch positive bow-up (+pitch about x), roll
//! positive starboard-up (−roll about y). A body-to-lab matrix is built
//! heading first: R = Rz(−yaw) · Rx(pitch) · Ry(−roll).

use nalgebra::{Matrix3, Vector3};

/// A lab or body axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

/// The rotation by `angle_rad` about `axis` (right-handed) and its first and
/// second derivatives with respect to the angle.
pub fn rotation_with_derivatives(axis: Axis, angle_rad: f64) -> [Matrix3<f64>; 3] {
    let (s, c) = angle_rad.sin_cos();
    match axis {
        Axis::X => [
            Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            Matrix3::new(0.0, 0.0, 0.0, 0.0, -s, -c, 0.0, c, -s),
            Matrix3::new(0.0, 0.0, 0.0, 0.0, -c, s, 0.0, -s, -c),
        ],
        Axis::Y => [
            Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            Matrix3::new(-s, 0.0, c, 0.0, 0.0, 0.0, -c, 0.0, -s),
            Matrix3::new(-c, 0.0, -s, 0.0, 0.0, 0.0, s, 0.0, -c),
        ],
        Axis::Z => [
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            Matrix3::new(-s, -c, 0.0, c, -s, 0.0, 0.0, 0.0, 0.0),
            Matrix3::new(-c, s, 0.0, -s, -c, 0.0, 0.0, 0.0, 0.0),
        ],
    }
}

/// The rotation by `angle_rad` about `axis`.
pub fn rotation(axis: Axis, angle_rad: f64) -> Matrix3<f64> {
    rotation_with_derivatives(axis, angle_rad)[0]
}

/// Body-to-lab matrix from yaw, pitch, roll (rad) in the memo's conventions.
pub fn body_to_lab(yaw_rad: f64, pitch_rad: f64, roll_rad: f64) -> Matrix3<f64> {
    rotation(Axis::Z, -yaw_rad) * rotation(Axis::X, pitch_rad) * rotation(Axis::Y, -roll_rad)
}

/// Attitude of a body-to-lab matrix: (pitch, roll, yaw) in rad, the inverse
/// of [`body_to_lab`] for |pitch| < 90°.
pub fn attitude(body_to_lab: &Matrix3<f64>) -> (f64, f64, f64) {
    let m = body_to_lab;
    // Forward axis (column y): z component is sin(pitch), x/y give the heading.
    let pitch = m[(2, 1)].clamp(-1.0, 1.0).asin();
    let yaw = m[(0, 1)].atan2(m[(1, 1)]);
    // Starboard axis z-component sin(roll)cos(pitch), up axis cos(roll)cos(pitch).
    let roll = m[(2, 0)].atan2(m[(2, 2)]);
    (pitch, roll, yaw)
}

/// The vector of a skew-symmetric matrix (Ω× → Ω).
pub fn unskew(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_differences() {
        let h = 1e-5;
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let [_, d1, d2] = rotation_with_derivatives(axis, 0.7);
            let num1 = (rotation(axis, 0.7 + h) - rotation(axis, 0.7 - h)) / (2.0 * h);
            let num2 = (rotation(axis, 0.7 + h) - 2.0 * rotation(axis, 0.7)
                + rotation(axis, 0.7 - h))
                / (h * h);
            assert!((d1 - num1).norm() < 1e-8);
            assert!((d2 - num2).norm() < 1e-4);
        }
    }

    #[test]
    fn attitude_inverts_and_signs_follow_the_memo() {
        let (p, r, y) = attitude(&body_to_lab(0.3, -0.2, 0.1));
        assert!((p + 0.2).abs() < 1e-12 && (r - 0.1).abs() < 1e-12 && (y - 0.3).abs() < 1e-12);
        // Positive yaw turns the bow (+y) to starboard (+x).
        assert!((body_to_lab(0.1, 0.0, 0.0) * Vector3::y()).x > 0.0);
        // Positive pitch raises the bow; positive roll raises starboard.
        assert!((body_to_lab(0.0, 0.1, 0.0) * Vector3::y()).z > 0.0);
        assert!((body_to_lab(0.0, 0.0, 0.1) * Vector3::x()).z > 0.0);
    }
}
