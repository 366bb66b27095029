//! A minimal XML well-formedness check for the tests: tags balance, attributes are quoted, no
//! stray '<' or '&'.

/// Checks that every element opened is closed, in order.
pub(crate) fn well_formed(svg: &str) -> Result<(), String> {
    let mut stack: Vec<String> = vec![];
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        let text = &rest[..i];
        if text.contains('>') {
            return Err(format!("stray '>' in text {text:?}"));
        }
        for (k, _) in text.match_indices('&') {
            let t = &text[k..];
            if !["&amp;", "&lt;", "&gt;"].iter().any(|e| t.starts_with(e)) {
                return Err(format!("unescaped '&' in {text:?}"));
            }
        }
        let j = rest[i..].find('>').ok_or("unterminated tag")? + i;
        let tag = &rest[i + 1..j];
        if tag.contains('<') {
            return Err(format!("'<' inside tag {tag:?}"));
        }
        if !tag.matches('"').count().is_multiple_of(2) {
            return Err(format!("unbalanced quotes in {tag:?}"));
        }
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack
                .pop()
                .ok_or(format!("closing {name} with nothing open"))?;
            if open != name.trim() {
                return Err(format!("closing {name} but {open} is open"));
            }
        } else if !tag.ends_with('/') {
            let name = tag.split_whitespace().next().ok_or("empty tag")?;
            stack.push(name.to_string());
        }
        rest = &rest[j + 1..];
    }
    if !rest.trim().is_empty() {
        return Err(format!("text after the root: {rest:?}"));
    }
    match stack.as_slice() {
        [] => Ok(()),
        s => Err(format!("unclosed {s:?}")),
    }
}

#[test]
fn the_checker_rejects_broken_svg() {
    assert!(well_formed("<svg><g></svg>").is_err());
    assert!(well_formed("<svg><text>a < b</text></svg>").is_err());
    assert!(well_formed("<svg><text>a & b</text></svg>").is_err());
    assert!(well_formed(r#"<svg a="1><rect/></svg>"#).is_err());
    assert!(well_formed("<svg><g><rect/></g><text>a &amp; b</text></svg>").is_ok());
}
