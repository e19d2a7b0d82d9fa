//! Loop unrolling of WGSL source text, for drivers that keep loops as loops.
//!
//! Lavapipe (Mesa 22.3, the one in Debian 12) treats a buffer offset as the same for every lane
//! only when it is built from constants; the counter of a loop is not. Inside a loop every load
//! of the chain's constants therefore becomes a gather, and every private array indexed by the
//! joint becomes memory, lane by lane. Forward kinematics with its joint loop unrolled by hand
//! ran twice as fast there. WGSL has no unroll attribute, and naga and Mesa's NIR left our loops
//! alone, so the source is unrolled here, once per pipeline.
//!
//! [`unroll`] expands every loop of the form
//! ```text
//! for (var j = A; j < B; j++) { body }
//! ```
//! whose bounds `A` and `B` are constant (integer literals and the named constants that the
//! pipeline fixes, such as `DOF`, joined by `+` and `-`) and whose body has no `break`,
//! `continue` or assignment to `j`: into one block `{ body }` per value, with `j` written as that
//! value. Any other loop stays as it is, so that the result computes the same as the source.

/// Unrolls the source's constant loops, with the values of `constants` for their names (loops
/// to any other name stay). A loop of more than `max_trips` iterations stays a loop.
/// Line comments are dropped first, so that no brace or name in a comment counts.
pub fn unroll(source: &str, constants: &[(&str, u32)], max_trips: u32) -> String {
    let mut s: String =
        source.lines().map(|l| l.split_once("//").map_or(l, |(code, _)| code)).collect::<Vec<_>>().join("\n");
    let mut from = 0;
    while let Some(at) = s[from..].find("for (var ").map(|i| i + from) {
        match expand(&s, at, constants, max_trips) {
            // Expand again from the same place: the copies' inner loops now have literal bounds.
            Some((end, copies)) => s.replace_range(at..end, &copies),
            None => from = at + 1,
        }
    }
    s
}

/// The loop at `at`, if it unrolls: where it ends, and its copies.
fn expand(s: &str, at: usize, constants: &[(&str, u32)], max_trips: u32) -> Option<(usize, String)> {
    let header_end = at + s[at..].find(") {")?;
    let header = &s[at + "for (var ".len()..header_end];
    let mut parts = header.split(';').map(str::trim);
    let (init, test, step) = (parts.next()?, parts.next()?, parts.next()?);
    let (var, start) = init.split_once(" = ")?;
    let (test_var, bound) = test.split_once(" < ")?;
    if !is_identifier(var) || test_var != var || step != format!("{var}++") {
        return None;
    }
    let (start, bound) = (evaluate(start, constants)?, evaluate(bound, constants)?);
    if bound.saturating_sub(start) > i64::from(max_trips) {
        return None;
    }
    let body_start = header_end + ") {".len();
    let body_end = closing_brace(s, body_start)?;
    let body = &s[body_start..body_end];
    let words = words(body);
    let assigns = |w: &(usize, &str)| {
        let rest = body[w.0 + w.1.len()..].trim_start();
        w.1 == var && (rest.starts_with("++") || rest.starts_with("--") || assigns_to(rest))
    };
    if words.iter().any(|w| w.1 == "break" || w.1 == "continue" || assigns(w)) {
        return None;
    }
    let mut copies = String::new();
    for value in start..bound {
        copies.push('{');
        let mut last = 0;
        for &(i, w) in &words {
            if w == var && !body[..i].ends_with('.') {
                copies.push_str(&body[last..i]);
                copies.push_str(&format!("{value}u"));
                last = i + w.len();
            }
        }
        copies.push_str(&body[last..]);
        copies.push('}');
    }
    Some((body_end + 1, copies))
}

/// Whether text after a name assigns to it (`=`, `+=`, ..., but not `==`).
fn assigns_to(rest: &str) -> bool {
    let op_end = rest.find(|c: char| !"+-*/%&|^<>=".contains(c)).unwrap_or(rest.len());
    let op = &rest[..op_end];
    op.ends_with('=') && !matches!(op, "==" | "<=" | ">=" | "!=")
}

/// The value of `A + B - ...`, each term an integer literal (with or without `u`) or a name in
/// `constants`.
fn evaluate(expr: &str, constants: &[(&str, u32)]) -> Option<i64> {
    let mut total = 0i64;
    let mut sign = 1;
    for (k, token) in expr.split_whitespace().enumerate() {
        if k % 2 == 1 {
            sign = match token {
                "+" => 1,
                "-" => -1,
                _ => return None,
            };
            continue;
        }
        let value = match constants.iter().find(|(name, _)| *name == token) {
            Some(&(_, v)) => i64::from(v),
            None => token.strip_suffix('u').unwrap_or(token).parse::<i64>().ok()?,
        };
        total += sign * value;
    }
    Some(total)
}

fn is_identifier(s: &str) -> bool {
    s.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The identifiers of `text`, with their byte offsets.
fn words(text: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices().chain([(text.len(), ' ')]) {
        let part = c.is_ascii_alphanumeric() || c == '_';
        match (start, part) {
            (None, true) => start = Some(i),
            (Some(s), false) => {
                let w = &text[s..i];
                // A number such as 12u is not a name.
                if !w.starts_with(|c: char| c.is_ascii_digit()) {
                    out.push((s, w));
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// The `}` that closes the block whose body starts at `from`.
fn closing_brace(s: &str, from: usize) -> Option<usize> {
    let mut depth = 1;
    for (i, c) in s[from..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return Some(from + i);
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_joint_loop_becomes_one_block_per_joint() {
        let src = "for (var j = 0u; j < DOF; j++) { h = f(h, j, q[at + j], s.j); }";
        assert_eq!(
            unroll(src, &[("DOF", 2)], 64),
            "{ h = f(h, 0u, q[at + 0u], s.j); }{ h = f(h, 1u, q[at + 1u], s.j); }"
        );
        assert_eq!(unroll(src, &[], 64), src, "DOF unknown: the loop stays");
        assert_eq!(unroll(src, &[("DOF", 65)], 64), src, "too many trips: the loop stays");
    }

    #[test]
    fn nested_loops_unroll_with_the_outer_value() {
        let src = "for (var i = 1u; i < DOF - 1u; i++) { for (var k = 0u; k < i; k++) { m[i][k] = 0.0; } }";
        assert_eq!(
            unroll(src, &[("DOF", 4)], 64),
            "{ { m[1u][0u] = 0.0; } }{ { m[2u][0u] = 0.0; }{ m[2u][1u] = 0.0; } }"
        );
    }

    #[test]
    fn comments_do_not_count() {
        let src = "for (var j = 0u; j < 2u; j++) { // a { and a j\n x[j] = 0.0; }";
        assert_eq!(unroll(src, &[], 64), "{ \n x[0u] = 0.0; }{ \n x[1u] = 0.0; }");
    }

    #[test]
    fn loops_that_do_not_run_to_a_constant_stay() {
        for src in [
            "for (var k = 0u; k < n; k++) { x += 1.0; }",
            "for (var k = 0u; k < 3u; k++) { if (x) { break; } }",
            "for (var k = 0u; k < 3u; k++) { if (x) { continue; } }",
            "for (var k = 0u; k < 3u; k++) { k += 1u; }",
            "for (var k = 0u; k < 3u; k += 2u) { x += 1.0; }",
            "for (var k = 0u; k <= 3u; k++) { x += 1.0; }",
        ] {
            assert_eq!(unroll(src, &[("DOF", 7)], 64), src);
        }
        for src in [
            "for (var k = 0u; i < 3u; k++) { x += 1.0; }",
            "for (var k = 0u; k < 3u; k++) { k--; }",
            "for (var k = 0u; k < 3u; k++) { k -= 1u; }",
            "for (var k = 0u; k < D; k++) { x += 1.0; }",
        ] {
            assert_eq!(unroll(src, &[("DOF", 2)], 64), src, "{src}");
        }
        let compare = "for (var k = 0u; k < 2u; k++) { if (k == 1u) { x = 2.0; } }";
        assert_eq!(unroll(compare, &[], 64), "{ if (0u == 1u) { x = 2.0; } }{ if (1u == 1u) { x = 2.0; } }");
    }

    #[test]
    fn names_are_whole_words() {
        // A constant is found by its whole name, a loop variable may hold an underscore, and a
        // name that only contains the variable's is not the variable.
        let src = "for (var _j = 0u; _j < DOF; _j++) { q_j[_j] = j_0 + _j; }";
        let expected = "{ q_j[0u] = j_0 + 0u; }{ q_j[1u] = j_0 + 1u; }";
        assert_eq!(unroll(src, &[("DOF", 2), ("DOF2", 5)], 64), expected);
        let src = "for (var j = 0u; j < 2u; j++) { q_j[j] = j_0 + j; }";
        assert_eq!(unroll(src, &[], 64), "{ q_j[0u] = j_0 + 0u; }{ q_j[1u] = j_0 + 1u; }");
    }

    #[test]
    fn comparisons_of_the_variable_are_not_assignments() {
        let src = "for (var k = 0u; k < 2u; k++) { b = k <= 1u && k >= 0u && k != 3u; }";
        assert_eq!(
            unroll(src, &[], 64),
            "{ b = 0u <= 1u && 0u >= 0u && 0u != 3u; }{ b = 1u <= 1u && 1u >= 0u && 1u != 3u; }"
        );
    }
}
