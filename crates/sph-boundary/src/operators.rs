//! The normal and tangent operators of a surface at a contact point
//! (paper eqs. 19–24).

use glam::{DMat2, DVec2};

/// Normal operator `N = λ_N λ_Nᵀ` (19): projects a vector onto the unit
/// normal `λ_N`.
#[inline]
pub fn normal_operator(lambda_n: DVec2) -> DMat2 {
    DMat2::from_cols(lambda_n * lambda_n.x, lambda_n * lambda_n.y)
}

/// Tangent operator `T = I − N` (23); in 3D the paper writes it
/// `T = −[λ_N ×]²` (24), which is the same operator.
#[inline]
pub fn tangent_operator(lambda_n: DVec2) -> DMat2 {
    DMat2::IDENTITY - normal_operator(lambda_n)
}

/// Normal part `x_N = N x` (19) and tangential part `x_T = T x` (20) of a
/// vector, without forming the matrices.
#[inline(always)]
pub fn split(lambda_n: DVec2, x: DVec2) -> (DVec2, DVec2) {
    let xn = lambda_n * lambda_n.dot(x);
    (xn, x - xn)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: DMat2, b: DMat2) -> bool {
        (a - b).to_cols_array().iter().all(|v| v.abs() < 1e-14)
    }

    /// `T = −[λ×]²` evaluated in 3D with λ in the plane, restricted to the
    /// plane.
    fn tangent_from_cross(l: DVec2) -> DMat2 {
        let l3 = glam::DVec3::new(l.x, l.y, 0.0);
        let cross = glam::DMat3::from_cols(
            glam::DVec3::X.cross(l3) * -1.0,
            glam::DVec3::Y.cross(l3) * -1.0,
            glam::DVec3::Z.cross(l3) * -1.0,
        );
        // cross * v = l3 × v
        let t = -(cross * cross);
        DMat2::from_cols(t.x_axis.truncate(), t.y_axis.truncate())
    }

    proptest! {
        #[test]
        fn operator_identities(theta in 0.0f64..std::f64::consts::TAU, vx in -5.0f64..5.0, vy in -5.0f64..5.0) {
            let l = DVec2::from_angle(theta);
            let n = normal_operator(l);
            let t = tangent_operator(l);
            prop_assert!(close(n + t, DMat2::IDENTITY));
            prop_assert!(close(n * t, DMat2::ZERO));
            prop_assert!(close(t * n, DMat2::ZERO));
            prop_assert!(close(n * n, n));
            prop_assert!(close(t * t, t));
            prop_assert!(close(t, tangent_from_cross(l)));
            let v = DVec2::new(vx, vy);
            let (vn, vt) = split(l, v);
            prop_assert!((vn - n * v).length() < 1e-13);
            prop_assert!((vt - t * v).length() < 1e-13);
            prop_assert!(vn.dot(vt).abs() < 1e-12);
        }
    }
}
