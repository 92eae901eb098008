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
