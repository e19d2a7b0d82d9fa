//! The command line's one parser of whole numbers (counts, seeds, sizes), as the README writes
//! them: `1000000`, `1_000_000`, `1e6`, `4e7`; and its parser of real numbers within a range,
//! for the options that no library type checks. Each refuses what is not in its range with a
//! message that clap prefixes with the flag. And the parser of the library's named choices.

use screwbatch::names::Named;

/// `text` as a whole number, exactly: digits with `_` between them, or a decimal in scientific
/// notation whose value is whole (`4e7`, `2.5e3`); `4.5`, `1e-3` and `-1` are refused, saying why.
pub fn whole(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let example = "not a whole number (write one as 1000000, 1_000_000 or 1e6)";
    if t.starts_with('-') {
        return Err("negative: give a whole number from 0 (written as 1000000, 1_000_000 or 1e6)".into());
    }
    let t = t.strip_prefix('+').unwrap_or(t);
    let (mantissa, exponent) = match t.find(['e', 'E']) {
        Some(at) => (&t[..at], Some(&t[at + 1..])),
        None => (t, None),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    // Underscores between digits, as Rust and Python write them.
    let digits_of = |part: &str| -> Option<String> {
        let ok = !part.starts_with('_') && !part.ends_with('_') && !part.contains("__");
        (ok && part.chars().all(|c| c.is_ascii_digit() || c == '_')).then(|| part.replace('_', ""))
    };
    let (Some(int), Some(frac)) = (digits_of(int), digits_of(frac)) else {
        return Err(example.into());
    };
    if int.is_empty() && frac.is_empty() {
        return Err(example.into());
    }
    let exponent: i64 = match exponent {
        None => 0,
        Some(e) => e.parse().map_err(|_| example.to_string())?,
    };
    // The value is digits × 10^(exponent − fraction digits), whole only if that power is
    // non-negative once the digits' trailing zeros are counted in.
    let digits = format!("{int}{frac}");
    let digits = digits.trim_start_matches('0');
    let zeros = digits.len() - digits.trim_end_matches('0').len();
    let digits = digits.trim_end_matches('0');
    let power = exponent.saturating_sub(frac.len() as i64).saturating_add(zeros as i64);
    if digits.is_empty() {
        return Ok(0);
    }
    if power < 0 {
        return Err(example.into());
    }
    let too_big = || format!("more than {}", u64::MAX);
    let base: u64 = digits.parse().map_err(|_| too_big())?;
    let scale = u32::try_from(power).ok().and_then(|p| 10u64.checked_pow(p)).ok_or_else(too_big)?;
    base.checked_mul(scale).ok_or_else(too_big)
}

/// A whole number from `min` to `max`, parsed by [`whole`]: the value parser of every count,
/// seed and size option (clap names the flag in its error).
pub fn whole_in(min: u64, max: u64) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    move |text| {
        let x = whole(text)?;
        match (min..=max).contains(&x) {
            true => Ok(x),
            false => Err(format!("give {min} to {max}")),
        }
    }
}

/// [`whole_in`] as a `usize` (a count of things in memory), at most `max`.
pub fn whole_usize(
    min: u64,
    max: u64,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    let parse = whole_in(min, max.min(usize::MAX as u64));
    move |text| parse(text).map(|x| x as usize)
}

/// Any whole number of 64 bits (a seed).
pub fn any_whole(text: &str) -> Result<u64, String> {
    whole(text)
}

/// A finite real number above `min` (not at it) and at most `max`.
pub fn real_above(
    min: f64,
    max: f64,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text| match text.trim().parse::<f64>() {
        Ok(x) if x > min && x <= max => Ok(x),
        _ => Err(format!("give a number above {min}, at most {max}")),
    }
}

#[cfg(test)]
mod tests {
    use super::whole;

    #[test]
    fn whole_numbers_as_the_readme_writes_them() {
        for (text, value) in [
            ("0", 0),
            ("1000000", 1_000_000),
            ("1_000_000", 1_000_000),
            ("1e6", 1_000_000),
            ("4e7", 40_000_000),
            ("4E7", 40_000_000),
            ("2.5e3", 2500),
            ("1.0", 1),
            ("100e-2", 1),
            ("+7", 7),
            ("18446744073709551615", u64::MAX),
            ("0e999", 0),
        ] {
            assert_eq!(whole(text), Ok(value), "{text}");
        }
        for (text, why) in [
            ("4.5", "not a whole number"),
            ("1e-3", "not a whole number"),
            ("-1", "negative"),
            ("1e20", "more than"),
            ("18446744073709551616", "more than"),
            ("1e999999999999", "more than"),
            ("nan", "not a whole number (write one as"),
            ("inf", "not a whole number (write one as"),
            ("", "not a whole number (write one as"),
            ("1__0", "not a whole number (write one as"),
            ("_1", "not a whole number (write one as"),
            ("0x10", "not a whole number (write one as"),
            ("e5", "not a whole number (write one as"),
        ] {
            let e = whole(text).unwrap_err();
            assert!(e.contains(why), "{text}: {e}");
        }
    }
}

/// The value parser of a flag that takes one of the library's named choices (a backend, a
/// Jacobian's frame, a precision, a sampler, an algorithm): its possible values are the
/// library's one spelling table ([`Named`]), which clap lists in the help and in its error.
pub fn named<T: Named + Send + Sync>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    let values = T::all().iter().map(|v| PossibleValue::new(v.name()).aliases(v.aliases().iter().copied()));
    PossibleValuesParser::new(values).map(|name| T::parse_name(&name).expect("clap took one of its names"))
}
