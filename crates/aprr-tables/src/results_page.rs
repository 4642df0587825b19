//! The generated section of `docs/RESULTS.md`: `tables.md` between two marker lines, so nobody
//! copies numbers by hand.

use crate::error::{BEGIN, END, TablesError};
use std::path::Path;

/// `page` with the lines between [`BEGIN`] and [`END`] replaced by `section` (`Err` names the
/// missing marker).
pub fn replace_section(page: &str, section: &str) -> Result<String, &'static str> {
    let begin = page.find(BEGIN).ok_or(BEGIN)?;
    let after_begin = begin + BEGIN.len();
    let end = after_begin + page[after_begin..].find(END).ok_or(END)?;
    // The section's own top heading becomes a third-level one inside the page.
    let body = section
        .lines()
        .map(|l| match l.strip_prefix("# ") {
            Some(t) => format!("### {t}"),
            None => match l.strip_prefix("## ") {
                Some(t) => format!("#### {t}"),
                None => l.to_string(),
            },
        })
        .collect::<Vec<_>>()
        .join("\n");
    Ok(format!(
        "{}\n{body}\n{}",
        &page[..after_begin],
        &page[end..]
    ))
}

/// Rewrites the generated section of the results page at `path` with `section`.
pub fn update_results_page(path: &Path, section: &str) -> Result<(), TablesError> {
    let err = |source| TablesError::Io {
        path: path.display().to_string(),
        source,
    };
    let page = std::fs::read_to_string(path).map_err(err)?;
    let new = replace_section(&page, section).map_err(|marker| TablesError::NoMarker {
        path: path.display().to_string(),
        marker,
    })?;
    std::fs::write(path, new).map_err(|source| TablesError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only the text between the markers changes; headings move down two levels; a page
    /// without the markers is refused naming the missing one; a second update gives the same page.
    #[test]
    fn the_section_between_the_markers_is_replaced() {
        let page = format!("# Results\nabove\n{BEGIN}\nold\n{END}\nbelow\n");
        let new = replace_section(&page, "# T\n## Table 1\n| a |").unwrap();
        assert_eq!(
            new,
            format!("# Results\nabove\n{BEGIN}\n### T\n#### Table 1\n| a |\n{END}\nbelow\n")
        );
        assert_eq!(
            replace_section(&new, "# T\n## Table 1\n| a |").unwrap(),
            new
        );
        assert_eq!(replace_section("no markers", "x"), Err(BEGIN));
        assert_eq!(replace_section(&format!("{BEGIN}\n"), "x"), Err(END));
    }
}
