//! `(sin x, cos x)` of a few angles at once, for the kinematics hot path ([`crate::robot`]), without
//! branches so that the lanes vectorise: `x = θ_n + r` with `θ_n = n·π/128` and `|r| ≤ π/256`, then
//!
//! `sin x = sin θ_n + (sin θ_n · (cos r − 1) + cos θ_n · sin r)`, `cos x = cos θ_n + (cos θ_n · (cos r − 1) − sin θ_n · sin r)`
//!
//! with `sin θ_n`, `cos θ_n` from a table of the 256 steps of a turn (each entry to twice double precision) and `sin r`, `cos r − 1` from their Taylor series to `r⁷`, `r⁶` (the next terms are below
//! 10⁻²⁰). The table's leading term is correctly rounded and what is added to it is below 0.013 in size,
//! so each result is within about half an ulp of the exact value (the test checks 1 ulp against
//! [`f64::sin_cos`]). `|x| ≥` [`LIMIT`] and a non-finite `x` fall back to [`f64::sin_cos`].
//!
//! The reduction is Cody and Waite's (as fdlibm's `__ieee754_rem_pio2`, with its constants over 64): `n·STEP_1`
//! is exact while `|n| < 2²⁰`, so `x − n·STEP_1` is too, and `r` is good to 2⁻⁸⁵·|n| absolute.

/// The lanes of one call.
pub(crate) const LANES: usize = 4;

/// `n·STEP_1` is exact while `|x| < 2²⁰ · π/128 ≈ 25736`; larger angles take [`f64::sin_cos`].
const LIMIT: f64 = 16384.0;

/// `1.5 · 2⁵²`: adding it rounds to an integer (round to nearest), kept in the low mantissa bits.
const TO_INT: f64 = 6755399441055744.0;
/// `128/π`.
const INV_STEP: f64 = 64.0 * core::f64::consts::FRAC_2_PI;
/// `π/128` in two parts: fdlibm's `pio2_1` (the first 33 bits of π/2) and `pio2_1t` (the rest), over 64.
const STEP_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000) / 64.0;
const STEP_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331) / 64.0;

/// Taylor coefficients: `sin r = r + r·z·(S1 + z·(S2 + z·S3))`, `cos r − 1 = z·(C1 + z·(C2 + z·C3))`, `z = r²`.
const S1: f64 = -1.0 / 6.0;
const S2: f64 = 1.0 / 120.0;
const S3: f64 = -1.0 / 5040.0;
const C1: f64 = -0.5;
const C2: f64 = 1.0 / 24.0;
const C3: f64 = -1.0 / 720.0;

/// `sin(j·π/128)` for `j = 0..=64` as `[hi, lo]`: `hi` the nearest double, `lo` the nearest double to the rest
/// (computed to 80 digits).
const SIN: [[f64; 2]; 65] = [
    [0.0, 0.0],
    [0.024541228522912288, -9.186849012577878e-20],
    [0.049067674327418015, -6.79610372051828e-19],
    [0.07356456359966743, -2.7784941506273593e-18],
    [0.0980171403295606, -1.634582362244256e-18],
    [0.1224106751992162, 2.8354501489965335e-18],
    [0.14673047445536175, 3.726947147046568e-18],
    [0.17096188876030122, 9.19199801817591e-18],
    [0.19509032201612828, -7.991079068461731e-18],
    [0.2191012401568698, -3.6513812299150776e-19],
    [0.2429801799032639, -8.751431529719663e-18],
    [0.26671275747489837, 2.0941222578826688e-17],
    [0.2902846772544624, -1.892797870777425e-17],
    [0.31368174039889146, 1.4560447299968912e-17],
    [0.33688985339222005, -4.200094003347509e-19],
    [0.35989503653498817, -1.7601687123839282e-17],
    [0.3826834323650898, -1.0050772696461588e-17],
    [0.40524131400498986, 9.911140194289988e-18],
    [0.4275550934302821, 9.411189816295473e-18],
    [0.4496113296546066, 4.883192423203524e-18],
    [0.47139673682599764, 6.516678136069013e-18],
    [0.49289819222978404, -1.0257831676562186e-18],
    [0.5141027441932218, -4.5712707523615624e-17],
    [0.5349976198870973, -5.3683132708358134e-17],
    [0.5555702330196022, 4.709410940561677e-17],
    [0.5758081914178453, -3.7909495458942734e-17],
    [0.5956993044924334, -1.3438641936579467e-17],
    [0.6152315905806268, 2.623141776726695e-17],
    [0.6343932841636455, 1.0420901929280035e-17],
    [0.6531728429537768, 8.569564206002624e-18],
    [0.6715589548470184, -4.048903774929669e-17],
    [0.6895405447370669, -1.588932329480679e-17],
    [core::f64::consts::FRAC_1_SQRT_2, -4.833646656726457e-17],
    [0.7242470829514669, 2.9198471334403004e-17],
    [0.7409511253549591, -1.4708616952297345e-17],
    [0.7572088465064846, -1.9909098777335502e-17],
    [0.773010453362737, -3.256590703364977e-17],
    [0.7883464276266062, 3.439699315405971e-17],
    [0.8032075314806449, -3.306060980481491e-17],
    [0.8175848131515837, -1.4883149812426772e-17],
    [0.8314696123025452, 1.4073856984728024e-18],
    [0.8448535652497071, -4.363136029687964e-17],
    [0.8577286100002721, -4.818344793633662e-17],
    [0.8700869911087115, -4.188851086854997e-17],
    [0.881921264348355, -1.9843248405890562e-17],
    [0.8932243011955153, -4.116123915190891e-18],
    [0.9039892931234433, -6.609754468748431e-18],
    [0.9142097557035307, -3.631618252781442e-17],
    [0.9238795325112867, 1.7645047084336677e-17],
    [0.9329927988347388, 4.2041415555384355e-17],
    [0.9415440651830208, -2.789637954769834e-17],
    [0.9495281805930367, -7.55441519280433e-18],
    [0.9569403357322088, 4.05538698618757e-17],
    [0.9637760657954398, 2.646395056122003e-17],
    [0.970031253194544, 1.8365300348428844e-17],
    [0.9757021300385286, -2.5572556081259686e-17],
    [0.9807852804032304, 1.8546939997825006e-17],
    [0.9852776423889412, 2.3155637027900207e-17],
    [0.989176509964781, -4.098730993704711e-17],
    [0.99247953459871, 3.1093055095428906e-17],
    [0.9951847266721969, -4.248691367830441e-17],
    [0.9972904566786902, 9.164769537110173e-18],
    [0.9987954562051724, -1.2291693337075465e-17],
    [0.9996988186962042, -2.985148640379975e-17],
    [1.0, 0.0],
];

/// `[sin_hi, sin_lo, cos_hi, cos_lo]` of `j·π/128` for `j < 256` (a whole turn), from [`SIN`] by symmetry:
/// `cos(m·π/128) = sin((64 − m)·π/128)`, and each quarter turn maps `(sin, cos)` to `(cos, −sin)` (exact).
const TABLE: [[f64; 4]; 256] = {
    let mut t = [[0.0; 4]; 256];
    let mut j = 0;
    while j < 256 {
        let (m, quarter) = (j % 64, j / 64);
        let (s, c) = (SIN[m], SIN[64 - m]);
        t[j] = match quarter {
            0 => [s[0], s[1], c[0], c[1]],
            1 => [c[0], c[1], -s[0], -s[1]],
            2 => [-s[0], -s[1], -c[0], -c[1]],
            _ => [-c[0], -c[1], s[0], s[1]],
        };
        j += 1;
    }
    t
};

/// `(sin x, cos x)` per lane.
#[inline(always)]
pub(crate) fn sin_cos(x: &[f64; LANES]) -> ([f64; LANES], [f64; LANES]) {
    let mut s = [0.0; LANES];
    let mut c = [0.0; LANES];
    for i in 0..LANES {
        (s[i], c[i]) = lane(x[i]);
    }
    if !x.iter().fold(true, |ok, x| ok & (x.abs() < LIMIT)) {
        fallback(x, &mut s, &mut c);
    }
    (s, c)
}

/// [`f64::sin_cos`] for the lanes out of range.
#[cold]
#[inline(never)]
fn fallback(x: &[f64; LANES], s: &mut [f64; LANES], c: &mut [f64; LANES]) {
    for i in 0..LANES {
        if !(x[i].abs() < LIMIT) {
            (s[i], c[i]) = x[i].sin_cos();
        }
    }
}

/// One lane, without branches (see the module docs).
#[inline(always)]
fn lane(x: f64) -> (f64, f64) {
    let shifted = x * INV_STEP + TO_INT;
    let n_bits = shifted.to_bits();
    let n = shifted - TO_INT;
    let r = (x - n * STEP_1) - n * STEP_1T;
    let z = r * r;
    let sin_r = r + r * z * (S1 + z * (S2 + z * (S3)));
    let cos_r1 = z * (C1 + z * (C2 + z * C3));
    let [s_hi, s_lo, c_hi, c_lo] = TABLE[(n_bits & 255) as usize];
    let sin_x = s_hi + (s_lo + (s_hi * cos_r1 + c_hi * sin_r));
    let cos_x = c_hi + (c_lo + (c_hi * cos_r1 - s_hi * sin_r));
    (sin_x, cos_x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `|a − b|` in units of the last place of `b` (of 0.5 for `|b| < 0.5`: the error is absolute there).
    fn ulps(a: f64, b: f64) -> f64 {
        let b_abs = b.abs().max(0.5);
        (a - b).abs() / (b_abs.next_up() - b_abs)
    }

    fn check(xs: &[f64]) -> f64 {
        let mut worst = 0.0_f64;
        for chunk in xs.chunks(LANES) {
            let mut x = [0.0; LANES];
            x[..chunk.len()].copy_from_slice(chunk);
            let (s, c) = sin_cos(&x);
            for i in 0..chunk.len() {
                let (s_ref, c_ref) = x[i].sin_cos();
                if !x[i].is_finite() {
                    assert!(s[i].is_nan() && c[i].is_nan(), "{}", x[i]);
                    continue;
                }
                worst = worst.max(ulps(s[i], s_ref)).max(ulps(c[i], c_ref));
            }
        }
        worst
    }

    #[test]
    fn agrees_with_std_within_an_ulp() {
        // A dense sweep of the joint range, the quadrant boundaries and their neighbours, and large angles.
        let mut xs: Vec<f64> = (-200_000..=200_000).map(|i| i as f64 * 1e-4).collect();
        for k in -64..=64 {
            let b = k as f64 * core::f64::consts::FRAC_PI_2;
            xs.extend([b, b.next_up(), b.next_down(), b + 1e-9, b - 1e-9, b * 0.5]);
        }
        for e in -60..20 {
            let x = 2.0_f64.powi(e);
            xs.extend([x, -x, x * 1.3, -x * 0.7]);
        }
        xs.extend([0.0, -0.0, 1e4 + 0.3, -1.5e4, 16_383.9]);
        let worst = check(&xs);
        eprintln!("worst {worst} ulp");
        assert!(worst <= 1.0, "worst {worst} ulp");
    }

    #[test]
    fn huge_and_non_finite_angles_fall_back_to_std() {
        let xs = [16384.0, -1.0e6, 3.0e7, 1e300, f64::MAX, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        for chunk in xs.chunks(LANES) {
            let x: [f64; LANES] = chunk.try_into().unwrap();
            let (s, c) = sin_cos(&x);
            for i in 0..LANES {
                let (s_ref, c_ref) = x[i].sin_cos();
                assert!(s[i].to_bits() == s_ref.to_bits() || (s[i].is_nan() && s_ref.is_nan()), "{}", x[i]);
                assert!(c[i].to_bits() == c_ref.to_bits() || (c[i].is_nan() && c_ref.is_nan()), "{}", x[i]);
            }
        }
    }

    #[test]
    fn signs_of_zero_and_exact_values() {
        let (s, c) = sin_cos(&[0.0, -0.0, 1e-300, -1e-300]);
        assert_eq!(s, [0.0, -0.0, 1e-300, -1e-300]);
        assert_eq!(c, [1.0; 4]);
    }
}
