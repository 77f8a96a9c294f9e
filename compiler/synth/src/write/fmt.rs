//! Fast fixed-point number formatting: the writers print millions of numbers, and
//! `format!("{:.6}")` is the slowest part of a naive writer.

/// Appends `value` with exactly `decimals` digits after the point (at most 9), rounded half
/// away from zero; never `-0.000000`. Values too large for the fast path use `format!`.
pub fn push_fixed(out: &mut Vec<u8>, value: f64, decimals: u32) {
    let decimals = decimals.min(9);
    let scale = 10u64.pow(decimals);
    let scaled = (value * scale as f64).round();
    if !scaled.is_finite() || scaled.abs() >= 9.0e15 {
        out.extend_from_slice(format!("{value:.prec$}", prec = decimals as usize).as_bytes());
        return;
    }
    let mut magnitude = scaled.abs() as u64;
    if scaled < 0.0 && magnitude != 0 {
        out.push(b'-');
    }
    let fraction = magnitude % scale;
    magnitude /= scale;
    push_integer(out, magnitude);
    if decimals > 0 {
        out.push(b'.');
        let mut digits = [b'0'; 9];
        let mut rest = fraction;
        for slot in digits[..decimals as usize].iter_mut().rev() {
            *slot = b'0' + (rest % 10) as u8;
            rest /= 10;
        }
        out.extend_from_slice(&digits[..decimals as usize]);
    }
}

/// Appends a non-negative integer.
pub fn push_integer(out: &mut Vec<u8>, mut value: u64) {
    let mut digits = [0u8; 20];
    let mut at = digits.len();
    loop {
        at -= 1;
        digits[at] = b'0' + (value % 10) as u8;
        value /= 10;
        if value == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[at..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(value: f64, decimals: u32) -> String {
        let mut out = Vec::new();
        push_fixed(&mut out, value, decimals);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn matches_the_standard_formatting() {
        for value in [
            0.0,
            1.5,
            -0.25,
            0.0000004,
            -0.0000004,
            123.456789,
            -987.0000005,
            1e6,
        ] {
            assert_eq!(
                fixed(value, 6),
                format!("{:.6}", value).replace("-0.000000", "0.000000")
            );
        }
        assert_eq!(fixed(-0.0, 3), "0.000");
        assert_eq!(fixed(2.0, 0), "2");
        assert_eq!(fixed(1e300, 2).len(), format!("{:.2}", 1e300).len());
    }
}
