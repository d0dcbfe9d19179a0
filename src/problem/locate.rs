//! The line of an entry named in an error: `[bodies].link3`, `[points].A`,
//! `[synthesis].free[3]`, `[synthesis].bounds_for."B.y"`, `[[synthesis.target]] 2`, found on
//! the spans of the parsed document (the deepest part of the entry that the file holds).

use toml_edit::{Document, Item, Value};

/// The 1-based line of `entry` in `text`, or None where the file does not hold it.
pub(super) fn entry_line(text: &str, entry: &str) -> Option<usize> {
    let doc = Document::parse(text).ok()?;
    let offset = entry_offset(doc.as_item(), entry)?;
    Some(text[..offset.min(text.len())].matches('\n').count() + 1)
}

fn entry_offset(root: &Item, entry: &str) -> Option<usize> {
    if let Some(rest) = entry.strip_prefix("[[") {
        // `[[a.b]] k`: the k-th table of the array of tables a.b.
        let (name, rest) = rest.split_once("]]")?;
        let item = descend(root, &split_keys(name))?.0?;
        let k: usize = rest
            .trim()
            .split(|c: char| !c.is_ascii_digit())
            .next()?
            .parse()
            .ok()?;
        let table = item.as_array_of_tables()?.get(k.checked_sub(1)?)?;
        return table.span().map(|s| s.start);
    }
    let rest = entry.strip_prefix('[')?;
    let (section, keys) = rest.split_once(']')?;
    let mut path = split_keys(section);
    path.extend(split_keys(keys.strip_prefix('.').unwrap_or("")));
    let (_, offset) = descend(root, &path)?;
    offset
}

/// Follows `path` (keys, each perhaps with an `[k]` index, 1-based) down from `root`: the item
/// reached (None past an index) and the offset of the deepest part found.
fn descend<'a>(root: &'a Item, path: &[String]) -> Option<(Option<&'a Item>, Option<usize>)> {
    let mut item = root;
    let mut offset = None;
    for seg in path {
        let (key, index) = match seg.split_once('[') {
            Some((k, i)) => (k, i.trim_end_matches(']').parse::<usize>().ok()),
            None => (seg.as_str(), None),
        };
        let Some((k, next)) = item.as_table_like().and_then(|t| t.get_key_value(key)) else {
            return Some((None, offset));
        };
        offset = k.span().or(next.span()).map(|s| s.start).or(offset);
        item = next;
        if let Some(i) = index {
            let value = item.as_array().and_then(|a| a.get(i.checked_sub(1)?));
            offset = value.and_then(Value::span).map(|s| s.start).or(offset);
            return Some((None, offset));
        }
    }
    Some((Some(item), offset))
}

/// `a.b."c.d"` as ["a", "b", "c.d"].
fn split_keys(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for c in s.chars() {
        match c {
            '"' => quoted = !quoted,
            '.' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out.retain(|k| !k.is_empty());
    out
}

#[cfg(test)]
mod tests {
    use super::entry_line;

    const TEXT: &str = r#"title = "t"

[points]
A = { x = 0.0, y = 0.0, fixed = true }
B = { x = 1.0, y = 0.0 }

[bodies]
ground = ["A"]
link3 = ["A", "B"]

[synthesis]
free = ["A", "B.x", "C"]
bounds_for = { "B.y" = [0.0, 1.0] }

[[synthesis.target]]
kind = "path"

[[synthesis.target]]
kind = "icr"
"#;

    #[test]
    fn entries_are_found_at_their_lines() {
        assert_eq!(entry_line(TEXT, "[points].B"), Some(5));
        assert_eq!(entry_line(TEXT, "[bodies].link3"), Some(9));
        assert_eq!(entry_line(TEXT, "[synthesis].free[3]"), Some(12));
        assert_eq!(entry_line(TEXT, "[synthesis].bounds_for.\"B.y\""), Some(13));
        assert_eq!(entry_line(TEXT, "[[synthesis.target]] 2"), Some(18));
        // Not in the file: the deepest part that is (the section), or nothing.
        assert_eq!(entry_line(TEXT, "[bodies].link9"), Some(7));
        assert_eq!(entry_line(TEXT, "[driver].segment"), None);
    }
}
