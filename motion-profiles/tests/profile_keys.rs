//! The key tables (`motion_profiles::keys`) cover every key of every
//! bundled profile, admit every bundled value, and are what
//! `docs/profile-keys.md` says.

use motion_profiles::keys::{self, Key};
use motion_profiles::{BUNDLED, BUNDLED_PLATFORMS};

/// Every leaf of a TOML table as a dotted path, but the `[[program]]` and
/// `[output.NAME]` tables (their own parsers check them).
fn leaves(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        if path == "program" || path == "output" {
            continue;
        }
        match v {
            toml::Value::Table(sub) => leaves(&path, sub, out),
            _ => out.push(path),
        }
    }
}

fn covers(name: &str, text: &str, table: &[Key]) {
    let t: toml::Table = toml::from_str(text).expect("parses");
    let mut paths = Vec::new();
    leaves("", &t, &mut paths);
    for p in &paths {
        assert!(
            table.iter().any(|k| k.path == p),
            "{name}: `{p}` has no entry in its key table"
        );
    }
    for k in table.iter().filter(|k| !k.optional) {
        assert!(
            paths.iter().any(|p| p == k.path),
            "{name}: the table's required `{}` is not in the bundled file",
            k.path
        );
    }
    keys::validate(name, &t, table).unwrap_or_else(|e| panic!("{name}: its own values: {e}"));
}

#[test]
fn every_key_of_every_bundled_profile_is_declared_and_every_bundled_value_admitted() {
    for (name, text) in BUNDLED {
        let model = toml::from_str::<toml::Table>(text).expect("parses")["model"]
            .as_str()
            .expect("model")
            .to_string();
        let table = motion_profiles::profile::model_keys(&model).expect("a table");
        covers(name, text, table);
    }
    for (name, text) in BUNDLED_PLATFORMS {
        covers(name, text, motion_profiles::platform_keys::keys());
    }
}

#[test]
fn every_table_declares_each_key_once_with_a_unit_or_none_and_what_it_is() {
    let mut tables: Vec<(&str, &[Key])> = ["mfu", "bm21", "ags17", "ww4"]
        .iter()
        .map(|m| (*m, motion_profiles::profile::model_keys(m).expect("table")))
        .collect();
    tables.push(("platform", motion_profiles::platform_keys::keys()));
    for (name, table) in tables {
        for (i, k) in table.iter().enumerate() {
            assert!(
                table[..i].iter().all(|o| o.path != k.path),
                "{name}: `{}` twice",
                k.path
            );
            assert!(!k.doc.is_empty(), "{name}: `{}` has no description", k.path);
        }
    }
}

#[test]
fn the_key_reference_in_docs_is_the_tables() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/profile-keys.md");
    let have = std::fs::read_to_string(file).expect("docs/profile-keys.md");
    assert!(
        have == motion_profiles::key_reference::reference(),
        "docs/profile-keys.md is not the tables: regenerate it with `launchsim profiles --keys > docs/profile-keys.md`"
    );
}
