// control.wgsl: hoop targets at time t, mirrors src/control.rs and the
// waveforms and phase law of src/cam.rs.
//
// Time is never a float sum: a hoop's phase in cycles is
// `f t + s z / lambda` with `t = n h`, n the integer substep counter, and is
// evaluated as `n * (f h) + offset` in 64-bit fixed point (2^-64 cycle per
// unit, wrapping at whole cycles), exact to ~1e-19 cycles after any number
// of substeps.
//
// The CPU evaluates the waveform in f64 and rounds the target path length
// to f32 once. A plain f32 evaluation here would differ from it by an ulp
// in about one target in ten, and a crawling mesh amplifies such a
// difference (stick-slip contacts) into millimetres within a second. So
// the waveform is evaluated in double-f32 ("df64", value = hi + lo, ~48
// bits, error-free transforms with Dekker's split, no FMA needed) and
// rounded to f32 once, as on the CPU: the two agree except when the exact
// target lies within ~1e-14 of an f32 rounding boundary.
//
// cos(2 pi u) uses a 256-entry table of cos and sin at multiples of
// 2 pi / 256 (df64, computed on the host in f64; `globals.trig_table`)
// and short Taylor series for the remainder, |x| < 2 pi / 256.
#import common

// ---- 64-bit fixed point on (lo, hi) u32 pairs ----

/// The full 64-bit product of two u32 as (lo, hi).
fn mul_wide(a: u32, b: u32) -> vec2<u32> {
    let a0 = a & 0xffffu;
    let a1 = a >> 16u;
    let b0 = b & 0xffffu;
    let b1 = b >> 16u;
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let p11 = a1 * b1;
    let mid = (p00 >> 16u) + (p01 & 0xffffu) + (p10 & 0xffffu);
    let lo = (p00 & 0xffffu) | (mid << 16u);
    let hi = p11 + (p01 >> 16u) + (p10 >> 16u) + (mid >> 16u);
    return vec2<u32>(lo, hi);
}

/// (a + b) mod 2^64.
fn add64(a: vec2<u32>, b: vec2<u32>) -> vec2<u32> {
    let lo = a.x + b.x;
    let carry = select(0u, 1u, lo < a.x);
    return vec2<u32>(lo, a.y + b.y + carry);
}

/// (a * b) mod 2^64.
fn mul64(a: vec2<u32>, b: vec2<u32>) -> vec2<u32> {
    let low = mul_wide(a.x, b.x);
    return vec2<u32>(low.x, low.y + a.x * b.y + a.y * b.x);
}

// ---- df64: double-f32 arithmetic, value = x.x + x.y, |x.y| <= ulp(x.x) / 2 ----

/// 2 pi as df64.
const DF_TAU = vec2<f32>(6.2831854820251465, -1.7484555314695172e-07);
/// 1 / 6 as df64.
const DF_SIXTH = vec2<f32>(0.1666666716337204, -4.967053879312289e-09);

/// a + b exactly, as (sum, error) (Knuth's TwoSum).
fn two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = opaque(a + b);
    let v = opaque(s - a);
    return vec2<f32>(s, (a - (s - v)) + (b - v));
}

/// a + b exactly, as (sum, error), for |a| >= |b|.
fn quick_two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = opaque(a + b);
    return vec2<f32>(s, b - (s - a));
}

/// Dekker's split of a into two 12-bit halves.
fn split_f32(a: f32) -> vec2<f32> {
    let t = opaque(4097.0 * a);
    let hi = opaque(t - opaque(t - a));
    return vec2<f32>(hi, a - hi);
}

/// a * b exactly, as (product, error) (Dekker's TwoProd, no FMA).
fn two_prod(a: f32, b: f32) -> vec2<f32> {
    let p = opaque(a * b);
    let x = split_f32(a);
    let y = split_f32(b);
    let e = opaque(opaque(opaque(x.x * y.x - p) + x.x * y.y) + x.y * y.x) + x.y * y.y;
    return vec2<f32>(p, e);
}

fn df_add(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let s = two_sum(a.x, b.x);
    let t = two_sum(a.y, b.y);
    let u = quick_two_sum(s.x, s.y + t.x);
    return quick_two_sum(u.x, u.y + t.y);
}

fn df_sub(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return df_add(a, -b);
}

fn df_mul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let p = two_prod(a.x, b.x);
    return quick_two_sum(p.x, p.y + (a.x * b.y + a.y * b.x));
}

/// sqrt in df64: the f32 root and one Newton step; 0 for x <= 0.
fn df_sqrt(a: vec2<f32>) -> vec2<f32> {
    if a.x <= 0.0 {
        return vec2<f32>(0.0);
    }
    let s = sqrt(a.x);
    let r = df_sub(a, two_prod(s, s));
    return quick_two_sum(s, r.x / (2.0 * s));
}

/// a < b for df64 values.
fn df_less(a: vec2<f32>, b: vec2<f32>) -> bool {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

fn df_clamp01(a: vec2<f32>) -> vec2<f32> {
    if df_less(a, vec2<f32>(0.0)) {
        return vec2<f32>(0.0);
    }
    if df_less(vec2<f32>(1.0, 0.0), a) {
        return vec2<f32>(1.0, 0.0);
    }
    return a;
}

/// The top 48 bits of a 64-bit fixed-point fraction as df64, exactly.
fn fixed_to_df(x: vec2<u32>) -> vec2<f32> {
    let hi = f32(x.y >> 8u) * 5.9604644775390625e-8; // 2^-24
    let lo = f32(((x.y & 0xffu) << 16u) | (x.x >> 16u)) * 3.552713678800501e-15; // 2^-48
    return two_sum(hi, lo);
}

/// u32 as df64, exactly.
fn u32_to_df(n: u32) -> vec2<f32> {
    return two_sum(f32(n & 0xffffff00u), f32(n & 0xffu));
}

/// cos(2 pi u) for u a 64-bit fixed-point fraction of a cycle.
fn cos_cycles(u: vec2<u32>) -> vec2<f32> {
    // u = i / 256 + b, 0 <= b < 1 / 256
    let i = u.y >> 24u;
    let b = two_sum(f32(u.y & 0xffffffu) * 2.3283064365386963e-10, f32(u.x >> 8u) * 1.3877787807814457e-17);
    let x = df_mul(DF_TAU, b);
    let z = df_mul(x, x);
    let zf = z.x;
    // cos x = 1 - z/2 + z^2/24 - z^3/720; sin x = x - x z/6 + x z^2/120 - x z^3/5040
    let cos_x = df_add(df_sub(vec2<f32>(1.0, 0.0), z * 0.5), vec2<f32>(zf * zf * (1.0 / 24.0 - zf / 720.0), 0.0));
    let sin_x = df_add(
        df_sub(x, df_mul(df_mul(x, z), DF_SIXTH)),
        vec2<f32>(x.x * zf * zf * (1.0 / 120.0 - zf / 5040.0), 0.0),
    );
    let at = globals.trig_table + 2u * i;
    return df_sub(df_mul(df64_table[at], cos_x), df_mul(df64_table[at + 1u], sin_x));
}

// ---- waveforms (cam::Waveform::shape) ----

/// The waveform `w(u)` in [0, 1] at the fixed-point phase `u`.
fn wave_shape(robot: RobotTable, u: vec2<u32>) -> vec2<f32> {
    if robot.actuation.waveform == WAVEFORM_CAM {
        // l = sqrt(1 + r^2 - 2 r cos phi); w = ((1 + r) - l) / (2 r)
        let l = df_sqrt(df_sub(robot.actuation.cam_a, df_mul(robot.actuation.cam_b, cos_cycles(u))));
        return df_clamp01(df_sub(robot.actuation.cam_d, df_mul(robot.actuation.cam_e, l)));
    }
    if robot.actuation.waveform == WAVEFORM_SINE {
        return df_add(vec2<f32>(0.5, 0.0), cos_cycles(u) * 0.5);
    }
    // WAVEFORM_TABLE: x = u n, i = floor(x), periodic linear interpolation
    let n = robot.actuation.table_len;
    let low = mul_wide(u.x, n);
    let high = mul_wide(u.y, n);
    let frac_lo = low.x;
    let frac_hi = low.y + high.x;
    let carry = select(0u, 1u, frac_hi < low.y);
    let i = min(high.y + carry, n - 1u);
    let frac = fixed_to_df(vec2<u32>(frac_lo, frac_hi));
    let a = df64_table[robot.actuation.table_start + i];
    let b = df64_table[robot.actuation.table_start + (i + 1u) % n];
    return df_add(a, df_mul(df_sub(b, a), frac));
}

/// Amplitude at substep counter `step` (time n h): smoothstep over the
/// actuation ramp, `ramp_rate = h / ramp` (0 = none).
fn ramp_amplitude(robot: RobotTable, step: vec2<u32>) -> vec2<f32> {
    if robot.actuation.ramp_rate.x <= 0.0 || step.y != 0u {
        return vec2<f32>(1.0, 0.0);
    }
    let q = df_mul(u32_to_df(step.x), robot.actuation.ramp_rate);
    if !df_less(q, vec2<f32>(1.0, 0.0)) {
        return vec2<f32>(1.0, 0.0);
    }
    let u = df_clamp01(q);
    return df_mul(df_mul(u, u), df_sub(vec2<f32>(3.0, 0.0), u * 2.0));
}

/// Activation `w` (df64) of hoop `k` of `robot` at substep counter `step`.
fn hoop_activation(robot: RobotTable, k: u32, step: vec2<u32>) -> vec2<f32> {
    let phase = add64(mul64(step, robot.actuation.cycles_per_step), hoops[k].phase_offset);
    return df_mul(ramp_amplitude(robot, step), wave_shape(robot, phase));
}

/// Target path length `P_0 - shortening_max w`, rounded to f32 once.
fn hoop_target(k: u32, w: vec2<f32>) -> f32 {
    let pull = df_add(two_prod(hoops[k].max_shortening, w.x), vec2<f32>(hoops[k].max_shortening * w.y, 0.0));
    let target_length = df_sub(vec2<f32>(hoops[k].rest_perimeter, 0.0), pull);
    return target_length.x + target_length.y;
}
