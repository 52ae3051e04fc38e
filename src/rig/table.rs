//! The table drive: φ(t) nearly sinusoidal ("very nearly a sinusoid, as shown
//! by the power spectrum in Figure 5"), with a small second harmonic from the
//! linkage. Evaluated analytically with its first two time derivatives.

/// One trial's table motion, φ(t) = A [sin(ωt + p1) + h sin(2ωt + p2)].
#[derive(Debug, Clone, PartialEq)]
pub struct TableMotion {
    pub amplitude_deg: f64,
    pub frequency_hz: f64,
    pub phase_deg: f64,
    /// Second-harmonic amplitude as a fraction of the fundamental (1-2 %).
    pub harmonic2_ratio: f64,
    pub harmonic2_phase_deg: f64,
}

impl TableMotion {
    /// (φ, φ̇, φ̈) in rad, rad/s, rad/s² at time `t_s`.
    pub fn angle_rate_acceleration(&self, t_s: f64) -> (f64, f64, f64) {
        if self.frequency_hz == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let amp = self.amplitude_deg.to_radians();
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let (s1, c1) = (w * t_s + self.phase_deg.to_radians()).sin_cos();
        let (s2, c2) = (2.0 * w * t_s + self.harmonic2_phase_deg.to_radians()).sin_cos();
        let h = self.harmonic2_ratio;
        (
            amp * (s1 + h * s2),
            amp * w * (c1 + 2.0 * h * c2),
            -amp * w * w * (s1 + 4.0 * h * s2),
        )
    }
}
