//! The one place where text reaches HTML or JavaScript. Pages are built only through
//! [`fill`], which puts each value into its slot in one pass over the template (a value is
//! never searched for other slots), escaped for where the slot is:
//!
//! - [`Slot::Text`]: HTML text or a quoted attribute value (`& < > " '` become entities);
//! - [`Slot::Json`]: a JSON value inside a `<script>` element, where `<`, `>`, `&` and the
//!   JavaScript line separators U+2028/U+2029 are written as `\u` escapes, so neither
//!   `</script>` nor `<!--` can appear and the JSON means the same to the script.
//!
//! Pages then show names only through `textContent` or the canvas, never `innerHTML`.

/// A value for one slot of a template, with how to escape it.
pub enum Slot<'a> {
    /// Plain text for HTML content or a quoted attribute.
    Text(&'a str),
    /// A JSON value for a script.
    Json(&'a serde_json::Value),
    /// JSON text already escaped by [`script_json`] (large embedded data built elsewhere).
    Escaped(&'a str),
}

/// HTML text: `&`, `<`, `>`, `"` and `'` as entities.
pub fn html_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Escapes serialised JSON for a `<script>` element (see the module documentation).
pub fn script_safe(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    out
}

/// A JSON value as script-safe text.
pub fn script_json(value: &serde_json::Value) -> String {
    script_safe(&value.to_string())
}

/// The template with every `name` slot replaced by its escaped value, in one pass.
///
/// # Panics
/// Never on user data: slot names come from the crate's own templates, and a template slot
/// with no value is left as it is (a bug in a template, visible in the page).
pub fn fill(template: &str, slots: &[(&str, Slot<'_>)]) -> String {
    let mut out = String::with_capacity(template.len());
    let mut rest = template;
    loop {
        let next = slots
            .iter()
            .filter_map(|(name, slot)| rest.find(name).map(|at| (at, *name, slot)))
            .min_by_key(|(at, name, _)| (*at, std::cmp::Reverse(name.len())));
        let Some((at, name, slot)) = next else {
            out.push_str(rest);
            return out;
        };
        out.push_str(&rest[..at]);
        match slot {
            Slot::Text(s) => out.push_str(&html_text(s)),
            Slot::Json(v) => out.push_str(&script_json(v)),
            Slot::Escaped(s) => out.push_str(s),
        }
        rest = &rest[at + name.len()..];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_is_never_searched_for_other_slots() {
        let page = fill(
            "<title>__TITLE__</title><script>const D = __DATA__;</script>",
            &[
                (
                    "__TITLE__",
                    Slot::Text("__DATA__<img src=x onerror=alert(1)>"),
                ),
                (
                    "__DATA__",
                    Slot::Json(&serde_json::json!({"name": "</script><!--<script>"})),
                ),
            ],
        );
        assert_eq!(
            page,
            "<title>__DATA__&lt;img src=x onerror=alert(1)&gt;</title>\
             <script>const D = {\"name\":\"\\u003c/script\\u003e\\u003c!--\\u003cscript\\u003e\"};</script>"
        );
    }

    #[test]
    fn script_json_reads_back_as_the_same_value() {
        let value = serde_json::json!(["a\u{2028}b", "<!--", "&amp;", "'\""]);
        let text = script_json(&value);
        assert!(!text.contains('<') && !text.contains('\u{2028}'));
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back, value);
    }
}
