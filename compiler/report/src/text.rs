//! Escaping and number formatting shared by the HTML, SVG and DOT writers.
//!
//! Entity names come from recordings and are untrusted: [`xml`] makes any text safe inside
//! XHTML/SVG text and attribute values, [`dot`] inside a Graphviz quoted string. Control
//! characters become visible Unicode control pictures (U+2400…), so a name with an escape
//! sequence or a newline stays one readable line. Numbers are printed with a fixed number of
//! decimals and never as `-0`, so the same input gives the same bytes.

/// The visible stand-in of a control character, or `None` when `c` is not one.
fn control_picture(c: char) -> Option<char> {
    match c {
        '\u{0}'..='\u{1f}' => char::from_u32(0x2400 + c as u32),
        '\u{7f}' => Some('\u{2421}'),
        '\u{80}'..='\u{9f}' => Some('\u{fffd}'),
        _ => None,
    }
}

/// `text` escaped for XML/HTML text and attribute values (`&`, `<`, `>`, `"`, `'`, and control
/// characters shown as control pictures).
pub fn xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(control_picture(c).unwrap_or(c)),
        }
    }
    out
}

/// Like [`xml`], but keeps newlines and tabs (for `<pre>` blocks such as the DSL text).
pub fn xml_block(text: &str) -> String {
    text.split('\n')
        .map(|line| xml(&line.replace('\t', "    ")))
        .collect::<Vec<_>>()
        .join("\n")
}

/// `text` escaped for the inside of a Graphviz quoted string: `\` and `"` are escaped, control
/// characters (newlines too) shown as control pictures, so no name can end the string or start
/// a Graphviz escape such as `\N`.
pub fn dot(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '"' => out.push_str("\\\""),
            _ => out.push(control_picture(c).unwrap_or(c)),
        }
    }
    out
}

/// `value` with `decimals` decimals; `-0` prints as `0` and a non-finite value as `0`.
pub fn num(value: f64, decimals: usize) -> String {
    if !value.is_finite() {
        return "0".to_owned();
    }
    let text = format!("{value:.decimals$}");
    if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
        text[1..].to_owned()
    } else {
        text
    }
}

/// At most `max` characters of `text`, with `…` when cut.
pub fn truncate(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        return text.to_owned();
    }
    if max == 0 {
        return String::new();
    }
    let mut out: String = text.chars().take(max.saturating_sub(1)).collect();
    out.push('…');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hostile_text_is_escaped() {
        assert_eq!(
            xml("a<b>&\"c'\u{1b}[31m\n"),
            "a&lt;b&gt;&amp;&quot;c&#39;\u{241b}[31m\u{240a}"
        );
        assert_eq!(dot("x\"y\\N\nz"), "x\\\"y\\\\N\u{240a}z");
        assert_eq!(xml_block("a\n<b>"), "a\n&lt;b&gt;");
    }

    #[test]
    fn numbers_are_fixed() {
        assert_eq!(num(-0.0001, 2), "0.00");
        assert_eq!(num(1.005, 1), "1.0");
        assert_eq!(num(f64::NAN, 1), "0");
        assert_eq!(num(-2.5, 1), "-2.5");
        assert_eq!(truncate("abcdef", 4), "abc…");
        assert_eq!(truncate("abc", 4), "abc");
    }
}
