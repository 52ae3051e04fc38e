//! Every number taken from the memo (TM 90-14) or its macros, in one place,
//! with the memo's wording beside it.

/// "rbig=0.7523" (macro accs); "Its radius is 0.752 m".
pub const ARM_RADIUS_M: f64 = 0.7523;
/// "g = 9.8062" (macro accs).
pub const GRAVITY_M_S2: f64 = 9.8062;
/// "Digitization was done at 3 Hz".
pub const SAMPLE_HZ: f64 = 3.0;
/// "6-pole Butterworth filter".
pub const FILTER_ORDER: u32 = 6;
/// "corner frequency of 1.0 Hz".
pub const FILTER_CORNER_HZ: f64 = 1.0;
/// "Limit = 4024 before 22 Mar, 4092 after" (macro readrig): the arm
/// encoder's full-scale count, file `limfr`.
pub const ARM_ENCODER_LIMIT: f64 = 4092.0;
/// "fly back in about 20 ms" (Data Acquisition).
pub const FLYBACK_S: f64 = 0.020;
/// Eq. 6 sums harmonics n = 1..8.
pub const ARM_HARMONICS: usize = 8;

/// Macro `expt`: incidental yaw α, roll β, pitch γ, each `mean + amp·sin(θ − phase)`
/// ("mean & amp in radians, phase in deg"), Table 1.
pub mod incidental {
    /// "yaw 0 .0082 114 0 .0082 114" (horizontal: mean amp phase; vertical: same).
    pub const YAW_MEAN_RAD: [f64; 2] = [0.0, 0.0];
    pub const YAW_AMP_RAD: f64 = 0.0082;
    pub const YAW_PHASE_DEG: f64 = 114.0;
    /// "rol -.0011 .0106 -171 .0026 .0106 -171".
    pub const ROLL_MEAN_RAD: [f64; 2] = [-0.0011, 0.0026];
    pub const ROLL_AMP_RAD: f64 = 0.0106;
    pub const ROLL_PHASE_DEG: f64 = -171.0;
    /// "pit -.0033 .0020 -21 -.0028 .0020 -21".
    pub const PITCH_MEAN_RAD: [f64; 2] = [-0.0033, -0.0028];
    pub const PITCH_AMP_RAD: f64 = 0.0020;
    pub const PITCH_PHASE_DEG: f64 = -21.0;
    /// "Offsets ... (in metres, rx positive in neg x direction)":
    /// gyro package horizontal "rx = 0.148, rz = 0.020", vertical "rx = 0.175, rz = -0.112".
    pub const GYRO_OFFSET_M: [(f64, f64); 2] = [(0.148, 0.020), (0.175, -0.112)];
    /// Small units: horizontal "a: rz = -0.005" (rx .148), vertical "b: rx = 0.147"
    /// (rz not legible; the vertical value -0.112 is assumed).
    pub const SMALL_OFFSET_M: [(f64, f64); 2] = [(0.148, -0.005), (0.147, -0.112)];
}

/// The calibrations the memo's macros apply to counts D (Appendix A).
pub mod calibration {
    /// readrig/watson: "addc 2 -1280.9 2; multc 2 0.021577 2" — yaw, bow to starboard positive.
    pub const YAW_OFFSET_COUNTS: f64 = -1280.9;
    pub const YAW_DEG_PER_COUNT: f64 = 0.021577;
    /// humino/schinc: "multc 2 1/46.346 2; addc 2 -25.94 2" — "Pitch = Dig./46.346 - 25.94".
    pub const TABLE_COUNTS_PER_DEG: f64 = 46.346;
    pub const INCLINOMETER_TABLE_OFFSET_DEG: f64 = -25.94;
    /// schacc: "Pitch or yaw = ... Dig./46.346 - 25.91".
    pub const ACCELEROMETER_TABLE_OFFSET_DEG: f64 = -25.91;
    /// readrig pit.mg2: "addc 51 61.6 51; multc 51 -0.01433 51" — nose-up positive.
    pub const GYRO_PITCH_OFFSET_COUNTS: f64 = 61.6;
    pub const GYRO_PITCH_DEG_PER_COUNT: f64 = -0.01433;
    /// roll.mg2: "addc 52 -25.43 52; multc 52 -0.0306 52" — starboard-up positive.
    pub const GYRO_ROLL_OFFSET_COUNTS: f64 = -25.43;
    pub const GYRO_ROLL_DEG_PER_COUNT: f64 = -0.0306;
    /// faac.mg2: "addc 53 3.9 53; multc 53 0.00143 53 ... Mean set to zero".
    pub const GYRO_FORE_OFFSET_COUNTS: f64 = 3.9;
    pub const GYRO_FORE_M_S2_PER_COUNT: f64 = 0.00143;
    /// laac.mg2: "addc 54 59.6 54; multc 54 0.00141 54 ... Mean set to zero".
    pub const GYRO_LAT_OFFSET_COUNTS: f64 = 59.6;
    pub const GYRO_LAT_M_S2_PER_COUNT: f64 = 0.00141;
    /// vacc.mg2: mean removed, "multc 56 0.00283 56; addc 56 g 56".
    pub const GYRO_VERT_M_S2_PER_COUNT: f64 = 0.00283;
    /// watson rate.mg2: "addc 51 -36 51; multc 51 -0.007413 51 ... 3 deg/s/V".
    pub const WATSON_OFFSET_COUNTS: f64 = -36.0;
    pub const WATSON_DEG_S_PER_COUNT: f64 = -0.007413;
    /// humino inc.mg2: "addc 51 -36 51; multc 51 -0.01483 51 ... 15 V for 90 deg".
    pub const HUMINO_OFFSET_COUNTS: f64 = -36.0;
    pub const HUMINO_DEG_PER_COUNT: f64 = -0.01483;
    /// schinc inc.mg2: "addc 51 342 51; multc 51 0.009958 51 ... 60 mV/deg".
    pub const SCHINC_OFFSET_COUNTS: f64 = 342.0;
    pub const SCHINC_DEG_PER_COUNT: f64 = 0.009958;
    /// schacc faac.mg2: "addc 51 -148 51; multc 51 0.002346 51 ... 255 mV/(m/s2)".
    pub const SCHACC_OFFSET_COUNTS: f64 = -148.0;
    pub const SCHACC_M_S2_PER_COUNT: f64 = 0.002346;
}

/// The sensors' constants (memo sensor sections; MAGIC-NOTES §4).
pub mod sensors {
    /// Humphrey CP17: "Its natural frequency is 3.2 Hz, with damping of 0.3."
    pub const HUMPHREY_INCLINOMETER_HZ: f64 = 3.2;
    pub const HUMPHREY_INCLINOMETER_DAMPING_RATIO: f64 = 0.3;
    /// Schaevitz Accustar: "has a resonant frequency of 0.5 Hz"; the decay rate
    /// 3.6 1/s is ours, chosen so Eqs. 12 and 13 give the memo's table
    /// (0.93, 0.79, 0.66; 0.72, 0.67, 0.61 s at 0.11, 0.21, 0.31 Hz) within
    /// 0.015 in gain and 0.016 s in delay.
    pub const SCHAEVITZ_INCLINOMETER_HZ: f64 = 0.5;
    pub const SCHAEVITZ_INCLINOMETER_DECAY_PER_S: f64 = 3.6;
    /// The memo's Table 1 for the Schaevitz inclinometer on the pitching
    /// table: (table frequency Hz, gain and delay s calculated by Eqs. 12
    /// and 13, gain observed on the rig): "0.93, 0.79, 0.66 and 0.72, 0.67,
    /// 0.61 s at 0.11, 0.21, 0.31 Hz (observed gains 0.94, 0.87, 0.79)".
    pub const SCHAEVITZ_TABLE_1: [(f64, f64, f64, f64); 3] = [
        (0.11, 0.93, 0.72, 0.94),
        (0.21, 0.79, 0.67, 0.87),
        (0.31, 0.66, 0.61, 0.79),
    ];
    /// LSMP-2: "The natural frequency is 131 Hz. The damping ratio, 0.71".
    pub const LSMP2_HZ: f64 = 131.0;
    pub const LSMP2_DAMPING_RATIO: f64 = 0.71;
    /// "the manufacturer's calibration of 2.50 V/g ... seems ... somewhat too
    /// small": the simulated unit's true sensitivity is 2 % higher.
    pub const LSMP2_NOMINAL_V_PER_G: f64 = 2.50;
    pub const LSMP2_TRUE_V_PER_G: f64 = 2.55;
    /// Watson: "3.18°/s/V, rather than 3°/s/V as specified by the manufacturer".
    pub const WATSON_NOMINAL_DEG_S_PER_V: f64 = 3.0;
    pub const WATSON_TRUE_DEG_S_PER_V: f64 = 3.18;
    /// "accelerations of the sensor cause less than one part per thousand":
    /// leakage, (°/s) per (m/s²) of fore-aft acceleration.
    pub const WATSON_ACCEL_LEAK_DEG_S_PER_M_S2: f64 = 5e-4;
    /// Gyro package: "the vertical reference ... can be 0.2° or so off".
    pub const GYRO_VERTICAL_ERROR_DEG: f64 = 0.2;
    /// "Suppose that the pitching action introduces roll equal to 1% of the pitch."
    pub const GYRO_PITCH_TO_ROLL: f64 = 0.01;
}
