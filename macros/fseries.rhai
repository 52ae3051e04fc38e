// macro fseries thetafr workfr outfr
// outfr = sum over n = 1..8 of a(n) sin(n theta) + b(n) cos(n theta), the arm's (omega - omega0)/omega0 (Eq. 6).
//
// thetafr holds theta in degrees; workfr, workfr+1 and workfr+2 are scratch.
// The coefficients are the arrays `a` and `b` that the sensor macro read
// with frar (Rhai counts from 0, so MAGIC's a(n) is a[n - 1]).

// Engine optimisation: the listing's loop, kept below as the reference,
// in one pass by `fourier` (one sine and cosine a point, the harmonics by
// the angle-addition recurrence; within 1e-15 of the loop). The scratch
// frames are left unwritten.
//   move(thetafr, outfr);
//   multc(outfr, 0, outfr);                     // start from zero over the point range
//   for n in 1..=8 {
//       multc(thetafr, n, workfr);              // n theta
//       sinfr(workfr, workfr + 1, 1);
//       multc(workfr + 1, a[n - 1], workfr + 1);    // a(n) sin(n theta)
//       add(workfr + 1, outfr, outfr);
//       cosfr(workfr, workfr + 2, 1);
//       multc(workfr + 2, b[n - 1], workfr + 2);    // b(n) cos(n theta)
//       add(workfr + 2, outfr, outfr);
//   }
let p = [];
let q = [];
for n in 1..=8 {
    p.push(a[n - 1]);                           // a(n) sin(n theta)
    q.push(b[n - 1]);                           // b(n) cos(n theta)
}
fourier(thetafr, outfr, p, q);
