//! Large digits for the live display: each character five rows high and
//! four columns wide (three of glyph, one of space), in block characters,
//! so that the weight reads from across the bench.

/// Rows of a large character.
pub const ROWS: usize = 5;

/// The glyph of one character (a space for one it has none of).
fn glyph(c: char) -> [&'static str; ROWS] {
    match c {
        '0' => ["███", "█ █", "█ █", "█ █", "███"],
        '1' => [" ██", "  █", "  █", "  █", "  █"],
        '2' => ["███", "  █", "███", "█  ", "███"],
        '3' => ["███", "  █", "███", "  █", "███"],
        '4' => ["█ █", "█ █", "███", "  █", "  █"],
        '5' => ["███", "█  ", "███", "  █", "███"],
        '6' => ["███", "█  ", "███", "█ █", "███"],
        '7' => ["███", "  █", "  █", "  █", "  █"],
        '8' => ["███", "█ █", "███", "█ █", "███"],
        '9' => ["███", "█ █", "███", "  █", "███"],
        '-' => ["   ", "   ", "███", "   ", "   "],
        '+' => ["   ", " █ ", "███", " █ ", "   "],
        '.' => ["   ", "   ", "   ", "   ", " █ "],
        _ => ["   ", "   ", "   ", "   ", "   "],
    }
}

/// `text` in large characters: [`ROWS`] lines.
pub fn big(text: &str) -> [String; ROWS] {
    let mut rows: [String; ROWS] = Default::default();
    for c in text.chars() {
        for (r, line) in glyph(c).iter().enumerate() {
            rows[r].push_str(line);
            rows[r].push(' ');
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_is_as_wide() {
        let b = big("-612.5");
        assert!(b.iter().all(|r| r.chars().count() == 6 * 4));
        assert_eq!(b[2], "███ ███   █ ███     ███ ");
        assert_eq!(b[4], "    ███   █ ███  █  ███ ");
    }
}
