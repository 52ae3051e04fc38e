// macro expt plate sensor
// Set the rig's incidental yaw, roll and pitch (memo Table 1, Eq. 4) and the sensor's offset from the bracket shaft.
//
// plate:  1 = horizontal (yawing) table, 0 = vertical (pitching) table
// sensor: 1 = the gyro-stabilised package, 0 = a small unit
//
// Each incidental angle is mean + amplitude * sin(theta - phase), one cycle per
// arm turn; means and amplitudes in radians, phases in degrees. The sensor sits
// at (-rx, 0, rz) metres from the shaft at the outer end of the chain (Eq. 5).

if plate != 0 && plate != 1 {
    throw `expt: plate must be 1 (horizontal table) or 0 (vertical table), found ${plate}`;
}
if sensor != 0 && sensor != 1 {
    throw `expt: sensor must be 1 (gyro package) or 0 (small unit), found ${sensor}`;
}

// Yaw alpha: the same on both tables. Its mean is zero by definition: the
// centre for yaw was chosen as the one that nulled lateral acceleration.
let ap00 = 0.0;
let ap0 = 0.0082;
let thap = 114.0;

// Roll beta and pitch gamma: the horizontal-table values first.
let be00 = -0.0011;
let be0 = 0.0106;
let thbe = -171.0;
let ga00 = -0.0033;
let ga0 = 0.0020;
let thga = -21.0;

// Sensor offset for the gyro package on the horizontal table.
let rx = 0.148;
let rz = 0.020;

if plate == 1 && sensor == 0 {
    // A small unit sits lower on the horizontal table (the listing's code
    // says -0.005; its margin note may read -0.050).
    rz = -0.005;
}
if plate == 0 {
    // The vertical table changes the mean roll and pitch, and the offset.
    be00 = 0.0026;
    ga00 = -0.0028;
    rx = if sensor == 1 { 0.175 } else { 0.147 };
    // The small unit's rz is not legible in the listing; the gyro
    // package's value is assumed.
    rz = -0.112;
}
