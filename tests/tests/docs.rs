//! The documents say what the code does: every status flag with its action
//! in PROTOCOL.md and the README, every configuration key in PROTOCOL.md,
//! and PROTOCOL.md's list of status words keeps the rules.

fn doc(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(name),
    )
    .unwrap()
}

#[test]
fn every_status_flag_and_its_action_is_documented() {
    let (readme, protocol) = (doc("README.md"), doc("PROTOCOL.md"));
    for f in elastica_proto::status::FLAGS {
        for (name, text) in [("README.md", &readme), ("PROTOCOL.md", &protocol)] {
            assert!(text.contains(f.name), "{name} does not name {}", f.name);
            assert!(
                text.contains(f.action),
                "{name} does not say what to do for {}",
                f.name
            );
        }
    }
}

#[test]
fn every_configuration_key_is_documented() {
    let protocol = doc("PROTOCOL.md");
    for k in elastica_proto::config_key::KEYS {
        let clears = if k.clears_zero_tare { "yes" } else { "no" };
        let row = format!("| {} | {} | {} | {clears} |", k.id, k.name, k.about);
        assert!(protocol.contains(&row), "PROTOCOL.md lacks the row {row}");
    }
}

#[test]
fn the_documented_status_words_keep_the_rules_and_say_what_to_do() {
    let protocol = doc("PROTOCOL.md");
    let mut n = 0;
    // The rows of the status-word table: four hex digits.
    let word = |l: &&str| {
        l.starts_with("| 0x")
            && l.get(4..9)
                .is_some_and(|h| h[..4].chars().all(|c| c.is_ascii_hexdigit()) && h.ends_with(' '))
    };
    for line in protocol.lines().filter(word) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let w = u16::from_str_radix(cells[1].trim_start_matches("0x"), 16).unwrap();
        assert!(elastica_proto::status::is_consistent(w), "{line}");
        assert!(
            cells[3].starts_with(elastica_proto::status::action(w)),
            "{line}"
        );
        n += 1;
    }
    assert!(n >= 20, "{n} status words listed");
}

/// The repository stands on its own: its own PHYSICS.md (citing the paper
/// and the lecture notes), which the code's comments refer to, and no
/// document points outside it.
#[test]
fn the_documents_stand_on_their_own() {
    let physics = doc("PHYSICS.md");
    assert!(physics.contains("Proc. R. Soc. A") && physics.contains("CISM"));
    for section in [
        "## Stability in sliding",
        "## Ways to read the weight",
        "## Checks and errata",
    ] {
        assert!(physics.contains(section), "PHYSICS.md lacks {section}");
    }
    // The briefs' folder beside the checkout, spelt so that this file does
    // not name it itself.
    let outside = ["..", "shared"].join("/");
    for name in [
        "README.md",
        "ARCHITECTURE.md",
        "PROTOCOL.md",
        "METROLOGY.md",
        "BENCHMARKS.md",
        "PHYSICS.md",
    ] {
        assert!(
            !doc(name).contains(&outside),
            "{name} points outside the repository"
        );
    }
}

/// Every file of the repository's own text: the documents and the Rust
/// sources of every crate.
fn own_texts() -> Vec<(String, String)> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for d in [
        "README.md",
        "PROTOCOL.md",
        "ARCHITECTURE.md",
        "METROLOGY.md",
    ] {
        out.push((d.to_string(), doc(d)));
    }
    let mut dirs: Vec<std::path::PathBuf> = [
        "core/src",
        "proto/src",
        "firmware/src",
        "sim/src",
        "host/src",
        "python/src",
    ]
    .iter()
    .map(|d| root.join(d))
    .collect();
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push((
                    p.display().to_string(),
                    std::fs::read_to_string(&p).unwrap(),
                ));
            }
        }
    }
    out
}

/// The numbers after `mark` in `text` (`Fig. 39`, `Figs. 40-42`: 39, 40,
/// 41, 42).
fn figures(text: &str) -> Vec<u32> {
    let mut v = Vec::new();
    for (i, _) in text.match_indices("Fig") {
        let rest = &text[i..];
        let Some(after) = rest
            .strip_prefix("Figs. ")
            .or_else(|| rest.strip_prefix("Fig. "))
        else {
            continue;
        };
        let span: String = after
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '-')
            .collect();
        let mut ends = span.split('-').filter_map(|n| n.parse::<u32>().ok());
        if let Some(a) = ends.next() {
            let b = ends.next().unwrap_or(a);
            v.extend(a..=b.max(a));
        }
    }
    v
}

/// The equation numbers cited in `text`: `(2NN)` not part of a word or a
/// call (`millis(200)` is not one).
fn equations(text: &str) -> Vec<String> {
    let b = text.as_bytes();
    let mut v = Vec::new();
    for (i, _) in text.match_indices('(') {
        let n = &text[i..];
        let cited = n.len() >= 5
            && n.as_bytes()[4] == b')'
            && n[1..4].chars().all(|c| c.is_ascii_digit())
            && n.as_bytes()[1] == b'2';
        let before = if i > 0 { b[i - 1] } else { b' ' };
        if cited && !(before.is_ascii_alphanumeric() || before == b'_') {
            v.push(n[..5].to_string());
        }
    }
    v
}

/// Every equation and figure of the notes cited anywhere in the
/// repository is in PHYSICS.md's map, and the map cites both sources in
/// full (their DOIs, the notes' ISBN).
#[test]
fn every_citation_of_the_sources_is_in_the_physics_map() {
    let physics = doc("PHYSICS.md");
    for id in [
        "doi:10.1098/rspa.2014.0232",
        "doi:10.1007/978-3-7091-1877-1",
        "ISBN\n  978-3-7091-1876-4",
        "Courses\n  and Lectures No. 562",
        "## Map of the notes' numbers",
    ] {
        assert!(physics.contains(id), "PHYSICS.md lacks {id:?}");
    }
    let map = &physics[physics.find("## Map").unwrap()..];
    let mut cited = 0;
    for (name, text) in own_texts() {
        for f in figures(&text) {
            cited += 1;
            assert!(
                map.contains(&format!("| Fig. {f} |")),
                "{name} cites Fig. {f}, which PHYSICS.md's map lacks"
            );
        }
        for e in equations(&text) {
            cited += 1;
            assert!(
                map.contains(&e),
                "{name} cites {e}, which PHYSICS.md's map lacks"
            );
        }
        for (i, _) in text.match_indices("section 7.") {
            let s = &text[i + 8..(i + 11).min(text.len())];
            assert!(
                map.contains(&format!("section {s}")) || physics.contains(&format!("{s} its")),
                "{name} cites section {s}"
            );
        }
    }
    assert!(cited > 10, "the scan finds the citations ({cited})");
    assert_eq!(figures("Figs. 40-42 and Fig. 39"), vec![40, 41, 42, 39]);
    assert_eq!(
        equations("eq. (213), millis(200), (215)1"),
        vec!["(213)", "(215)"]
    );
}
