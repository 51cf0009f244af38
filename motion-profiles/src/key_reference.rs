//! The profile-key reference (`docs/profile-keys.md`, `launchsim profiles
//! --keys`), made from every key table ([`crate::keys`]).

/// Every profile's keys as one Markdown document (`docs/profile-keys.md`,
/// `launchsim profiles --keys`): a table a model, then the platforms'.
pub fn reference() -> String {
    let mut s = String::from(
        "# Profile keys\n\nEvery key of the profiles `launchsim` loads, with its unit and the values the loader admits; a value outside them is refused at load, naming the file, the key and the value. What keys decide together (a propellant lighter than its rocket, a park time long enough) is checked after these and named the same way. Generated from the tables beside each profile's struct (`motion-profiles/src/keys.rs`): `launchsim profiles --keys > docs/profile-keys.md`.\n",
    );
    for model in ["mfu", "bm21", "ags17", "ww4"] {
        if let Some(keys) = crate::profile::model_keys(model) {
            s.push_str(&format!("\n## `model = \"{model}\"`\n\n"));
            s.push_str(&crate::keys::markdown(keys));
        }
    }
    s.push_str("\n## Platform profiles (`--platform`)\n\n");
    s.push_str(&crate::keys::markdown(crate::platform_keys::keys()));
    s
}
