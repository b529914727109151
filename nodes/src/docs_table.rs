//! The check that a page of `docs/` holds a table the code generates (`docs/qos.md`,
//! `docs/parameters.md`): the table starts at its header line and ends at the first blank line.

use std::path::Path;

/// Asserts that the page `docs/<page>` holds `want` from its line `header` on. With
/// `WRT_BLESS=1` it rewrites the table in the page instead (review the diff).
pub fn assert_page_holds(page: &str, header: &str, want: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../docs")
        .join(page);
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text
        .find(header)
        .unwrap_or_else(|| panic!("docs/{page} has the table header"));
    let len = text[start..]
        .find("\n\n")
        .map_or(text.len() - start, |i| i + 1);
    let have = &text[start..start + len];
    if have != want && std::env::var_os("WRT_BLESS").is_some() {
        let new = format!("{}{want}{}", &text[..start], &text[start + len..]);
        std::fs::write(&path, new).unwrap();
        return;
    }
    assert_eq!(
        have, want,
        "docs/{page}'s table is not the code's (rerun with WRT_BLESS=1 to rewrite it)"
    );
}
