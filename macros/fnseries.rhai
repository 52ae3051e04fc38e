// macro fnseries thetafr workfr outfr
// outfr = sum over n = 1..8 of n a(n) cos(n theta) - n b(n) sin(n theta), the arm's omega (d omega/d theta) / omega0^2 (Eq. 8).
//
// thetafr holds theta in degrees; workfr, workfr+1 and workfr+2 are scratch;
// the coefficients are the arrays `a` and `b` (a(n) is a[n - 1]).

// Engine optimisation: the listing's loop, kept below as the reference,
// in one pass by `fourier` (one sine and cosine a point, the harmonics by
// the angle-addition recurrence; within 1e-15 of the loop). The scratch
// frames are left unwritten.
//   move(thetafr, outfr);
//   multc(outfr, 0, outfr);
//   for n in 1..=8 {
//       multc(thetafr, n, workfr);                  // n theta
//       sinfr(workfr, workfr + 1, 1);
//       multc(workfr + 1, -1 * n * b[n - 1], workfr + 1);   // -n b(n) sin(n theta)
//       add(workfr + 1, outfr, outfr);
//       cosfr(workfr, workfr + 2, 1);
//       multc(workfr + 2, n * a[n - 1], workfr + 2);        // n a(n) cos(n theta)
//       add(workfr + 2, outfr, outfr);
//   }
let p = [];
let q = [];
for n in 1..=8 {
    p.push(-1 * n * b[n - 1]);                  // -n b(n) sin(n theta)
    q.push(n * a[n - 1]);                       // n a(n) cos(n theta)
}
fourier(thetafr, outfr, p, q);
