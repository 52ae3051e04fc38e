//! The arm: its angle θ(t) from the exact arm-speed law of Eq. 6,
//! dθ/dt = ω0 [1 + Σ a_n sin nθ + b_n cos nθ], integrated by RK4, with
//! θ̈ = ω dω/dθ evaluated exactly from the same law (not Eq. 8's linearisation).

use super::constants::ARM_HARMONICS;

/// The arm-speed law of one trial (Eq. 6).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSpeedLaw {
    /// ω0, rad/s (the θ-average of ω).
    pub omega0_rad_s: f64,
    pub a: [f64; ARM_HARMONICS],
    pub b: [f64; ARM_HARMONICS],
}

impl ArmSpeedLaw {
    /// The bracketed factor of Eq. 6 and its θ-derivative, f(θ) and f'(θ).
    pub fn speed_factor(&self, theta_rad: f64) -> (f64, f64) {
        self.speed_factor_from(theta_rad.sin_cos())
    }

    /// [`ArmSpeedLaw::speed_factor`] from (sin θ, cos θ) already known.
    fn speed_factor_from(&self, (s1, c1): (f64, f64)) -> (f64, f64) {
        let (mut sn, mut cn) = (s1, c1);
        let mut factor = 1.0;
        let mut slope = 0.0;
        for n in 0..ARM_HARMONICS {
            let order = (n + 1) as f64;
            factor += self.a[n] * sn + self.b[n] * cn;
            slope += order * (self.a[n] * cn - self.b[n] * sn);
            // sin/cos of (n+1)θ → (n+2)θ by the angle-addition recurrence.
            let next_s = sn * c1 + cn * s1;
            cn = cn * c1 - sn * s1;
            sn = next_s;
        }
        (factor, slope)
    }

    /// ω(θ), rad/s (Eq. 6): the factor of [`ArmSpeedLaw::speed_factor`] by
    /// the same operations (so the same bits), without the slope.
    #[inline]
    pub fn omega(&self, theta_rad: f64) -> f64 {
        let (s1, c1) = theta_rad.sin_cos();
        let (mut sn, mut cn) = (s1, c1);
        let mut factor = 1.0;
        for n in 0..ARM_HARMONICS {
            factor += self.a[n] * sn + self.b[n] * cn;
            let next_s = sn * c1 + cn * s1;
            cn = cn * c1 - sn * s1;
            sn = next_s;
        }
        self.omega0_rad_s * factor
    }

    /// (ω, θ̈ = ω dω/dθ), exact.
    pub fn omega_and_acceleration(&self, theta_rad: f64) -> (f64, f64) {
        self.omega_and_acceleration_from(theta_rad.sin_cos())
    }

    /// [`ArmSpeedLaw::omega_and_acceleration`] from (sin θ, cos θ) already
    /// known: the simulation needs them for the kinematics too, and one
    /// `sin_cos` of the same θ gives the same bits.
    pub fn omega_and_acceleration_from(&self, sin_cos_theta: (f64, f64)) -> (f64, f64) {
        let (factor, slope) = self.speed_factor_from(sin_cos_theta);
        let w0sq = self.omega0_rad_s * self.omega0_rad_s;
        (self.omega0_rad_s * factor, w0sq * factor * slope)
    }

    /// One classical RK4 step of dθ/dt = ω(θ).
    pub fn rk4_step(&self, theta_rad: f64, step_s: f64) -> f64 {
        self.rk4_step_from(theta_rad, self.omega(theta_rad), step_s)
    }

    /// The same step when ω(θ) is already known (the simulation has it from
    /// `omega_and_acceleration`): one evaluation of Eq. 6 fewer, same result.
    pub fn rk4_step_from(&self, theta_rad: f64, omega_rad_s: f64, step_s: f64) -> f64 {
        let k1 = omega_rad_s;
        let k2 = self.omega(theta_rad + 0.5 * step_s * k1);
        let k3 = self.omega(theta_rad + 0.5 * step_s * k2);
        let k4 = self.omega(theta_rad + step_s * k3);
        theta_rad + step_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> ArmSpeedLaw {
        let mut a = [0.0; 8];
        let mut b = [0.0; 8];
        for n in 0..8 {
            a[n] = 0.02 / (n + 1) as f64 * if n % 2 == 0 { 1.0 } else { -0.7 };
            b[n] = 0.015 / (n + 1) as f64;
        }
        ArmSpeedLaw {
            omega0_rad_s: 0.75,
            a,
            b,
        }
    }

    #[test]
    fn recurrence_matches_direct_sum_and_slope_matches_difference() {
        let law = law();
        for &theta in &[0.1, 1.7, 4.0] {
            let direct: f64 = 1.0
                + (0..8)
                    .map(|n| {
                        let k = (n + 1) as f64;
                        law.a[n] * (k * theta).sin() + law.b[n] * (k * theta).cos()
                    })
                    .sum::<f64>();
            let (factor, slope) = law.speed_factor(theta);
            assert!((factor - direct).abs() < 1e-14);
            let h = 1e-5;
            let numeric =
                (law.speed_factor(theta + h).0 - law.speed_factor(theta - h).0) / (2.0 * h);
            assert!((slope - numeric).abs() < 1e-8);
        }
    }

    #[test]
    fn rk4_period_matches_quadrature() {
        // Period = ∫ dθ/ω over one turn; integrate the ODE for that time.
        let law = law();
        let m = 20000;
        let period: f64 = (0..m)
            .map(|j| {
                2.0 * std::f64::consts::PI
                    / m as f64
                    / law.omega(2.0 * std::f64::consts::PI * j as f64 / m as f64)
            })
            .sum();
        let steps = 3000;
        let mut theta = 0.0;
        for _ in 0..steps {
            theta = law.rk4_step(theta, period / steps as f64);
        }
        assert!((theta - 2.0 * std::f64::consts::PI).abs() < 1e-9, "{theta}");
    }
}
