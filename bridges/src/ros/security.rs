//! ROS 2 security (SROS2) of the bridge's DDS participants, switched by the
//! environment as rcl reads it when a node starts:
//!
//! - `ROS_SECURITY_ENABLE=true` (exactly) turns it on;
//! - `ROS_SECURITY_STRATEGY=Enforce` (exactly): a missing or invalid enclave
//!   is a startup error; otherwise (permissive) the node starts without
//!   security after a warning;
//! - `ROS_SECURITY_KEYSTORE=<dir>`: the keystore (scripts/sros2-keystore);
//! - the enclave `<keystore>/enclaves/<enclave>` is
//!   `ROS_SECURITY_ENCLAVE_OVERRIDE` (absolute, `/a/b`) or the node's fully
//!   qualified name (`/<namespace>/<node>`), holding the six files of
//!   rmw_dds_common's layout ([`FILES`]).
//!
//! With the `sros2` feature, the participant gets RustDDS's built-in plugins
//! (PKI-DH authentication, access control with the signed governance and
//! permissions, AES-GCM crypto). Before that, each file is checked on its
//! own with OpenSSL — certificates against their CA and their dates, the key
//! against the certificate, both documents' S/MIME signatures against the
//! permissions CA — so that an error names the file and the reason
//! (RustDDS's own errors name neither). A refusal by RustDDS after those
//! checks (e.g. a grant whose subject is not the certificate's) is an error
//! in either strategy, as rmw's is. A build without the feature refuses
//! `ROS_SECURITY_ENABLE=true` under Enforce and warns otherwise.

use std::path::{Path, PathBuf};

use ros2_client::dds::rustdds::{DomainParticipant, DomainParticipantBuilder};

use super::config::RosError;

/// The enclave's files, as rmw_dds_common names them.
pub const FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// The `ROS_SECURITY_*` switches.
#[derive(Clone, Debug, Default)]
pub struct Switches {
    /// `ROS_SECURITY_ENABLE`.
    pub enable: Option<String>,
    /// `ROS_SECURITY_STRATEGY`.
    pub strategy: Option<String>,
    /// `ROS_SECURITY_KEYSTORE`.
    pub keystore: Option<String>,
    /// `ROS_SECURITY_ENCLAVE_OVERRIDE`.
    pub enclave_override: Option<String>,
}

impl Switches {
    /// The switches of this process's environment (empty values as unset).
    pub fn from_env() -> Self {
        let get = |k| std::env::var(k).ok().filter(|v| !v.is_empty());
        Self {
            enable: get("ROS_SECURITY_ENABLE"),
            strategy: get("ROS_SECURITY_STRATEGY"),
            keystore: get("ROS_SECURITY_KEYSTORE"),
            enclave_override: get("ROS_SECURITY_ENCLAVE_OVERRIDE"),
        }
    }

    fn enforce(&self) -> bool {
        self.strategy.as_deref() == Some("Enforce")
    }
}

/// What a node's participant gets.
#[derive(Debug, PartialEq, Eq)]
pub enum Plan {
    /// No security asked.
    Off,
    /// Asked, but the node starts without (permissive): the warning.
    Fallback(String),
    /// The enclave `name` in directory `dir`, its files checked.
    Secure {
        /// The enclave's name (`/a/b`).
        name: String,
        /// Its directory.
        dir: PathBuf,
    },
}

/// Decides for node `name` in `namespace`: the switches' odd values are
/// warned about on stderr; Enforce turns every reason not to secure into an
/// error that names the variable, directory or file.
pub fn plan(sw: &Switches, namespace: &str, name: &str) -> Result<Plan, RosError> {
    if let Some(v) = sw
        .strategy
        .as_deref()
        .filter(|v| !matches!(*v, "Enforce" | "Permissive"))
    {
        eprintln!(
            "launchsim: warning: ROS_SECURITY_STRATEGY={v} is neither Enforce nor Permissive: permissive (as rcl)"
        );
    }
    match sw.enable.as_deref() {
        Some("true") => {}
        Some(v) if v != "false" => {
            eprintln!(
                "launchsim: warning: ROS_SECURITY_ENABLE={v} is not 'true': ROS 2 security stays off (as rcl)"
            );
            return Ok(Plan::Off);
        }
        _ => return Ok(Plan::Off),
    }
    let enforce = sw.enforce();
    let why = |reason: String| {
        if enforce {
            Err(RosError::Config(format!(
                "ROS 2 security (ROS_SECURITY_STRATEGY=Enforce): {reason}"
            )))
        } else {
            Ok(Plan::Fallback(format!(
                "ROS 2 security NOT enabled (ROS_SECURITY_STRATEGY is not Enforce): {reason}"
            )))
        }
    };
    if !cfg!(feature = "sros2") {
        return why("ROS_SECURITY_ENABLE=true but this launchsim was built without the `sros2` feature (cargo build --features sros2)".into());
    }
    let enclave = match &sw.enclave_override {
        Some(e) if !e.starts_with('/') || e.split('/').skip(1).any(str::is_empty) => {
            return why(format!(
                "ROS_SECURITY_ENCLAVE_OVERRIDE={e}: an enclave is an absolute name, /a or /a/b"
            ));
        }
        Some(e) => e.clone(),
        None if namespace == "/" => format!("/{name}"),
        None => format!("{}/{name}", namespace.trim_end_matches('/')),
    };
    let Some(keystore) = &sw.keystore else {
        return why(
            "ROS_SECURITY_KEYSTORE is not set (the keystore directory, scripts/sros2-keystore)"
                .into(),
        );
    };
    let dir = Path::new(keystore)
        .join("enclaves")
        .join(enclave.trim_start_matches('/'));
    if !Path::new(keystore).is_dir() {
        return why(format!(
            "ROS_SECURITY_KEYSTORE={keystore}: no such directory"
        ));
    }
    if !dir.is_dir() {
        return why(format!(
            "no enclave {enclave} in the keystore: {} does not exist (scripts/sros2-keystore {keystore} {enclave})",
            dir.display()
        ));
    }
    for f in FILES {
        let p = dir.join(f);
        if let Err(e) = std::fs::File::open(&p) {
            return why(format!("enclave {enclave}: {}: {e}", p.display()));
        }
    }
    match check_files(&dir) {
        Ok(()) => Ok(Plan::Secure { name: enclave, dir }),
        Err(reason) => why(format!("enclave {enclave}: {reason}")),
    }
}

/// Builds the participant of node `name` in `namespace` from `b`, secured
/// as the environment asks (see the module's doc).
pub fn build(
    b: DomainParticipantBuilder,
    namespace: &str,
    name: &str,
) -> Result<DomainParticipant, RosError> {
    let built = match plan(&Switches::from_env(), namespace, name)? {
        Plan::Off => b.build(),
        Plan::Fallback(warning) => {
            eprintln!("launchsim: warning: {warning}");
            b.build()
        }
        Plan::Secure { name: enclave, dir } => return secured(b, &enclave, &dir),
    };
    built.map_err(|e| RosError::Dds(format!("creating the DDS participant: {e:?}")))
}

#[cfg(not(feature = "sros2"))]
fn check_files(_dir: &Path) -> Result<(), String> {
    unreachable!("plan() refuses security without the sros2 feature")
}

#[cfg(not(feature = "sros2"))]
fn secured(_: DomainParticipantBuilder, _: &str, _: &Path) -> Result<DomainParticipant, RosError> {
    unreachable!("plan() refuses security without the sros2 feature")
}

#[cfg(feature = "sros2")]
fn secured(
    b: DomainParticipantBuilder,
    enclave: &str,
    dir: &Path,
) -> Result<DomainParticipant, RosError> {
    use ros2_client::dds::rustdds::DomainParticipantSecurityConfigFiles as Files;
    let files = Files::with_ros_default_names(dir, String::new());
    let p = b.builtin_security(files).build().map_err(|e| {
        RosError::Config(format!(
            "ROS 2 security: RustDDS refused enclave {enclave} ({}): {e}",
            dir.display()
        ))
    })?;
    eprintln!(
        "launchsim: ROS 2 security on: enclave {enclave} ({}), strategy {}",
        dir.display(),
        if Switches::from_env().enforce() {
            "Enforce"
        } else {
            "Permissive"
        }
    );
    Ok(p)
}

#[cfg(feature = "sros2")]
use check::check_files;

/// Each file of an enclave checked on its own with OpenSSL.
#[cfg(feature = "sros2")]
mod check {
    use std::path::Path;

    use openssl::pkcs7::{Pkcs7, Pkcs7Flags};
    use openssl::pkey::{Id, PKey, Private};
    use openssl::stack::Stack;
    use openssl::x509::store::{X509Store, X509StoreBuilder};
    use openssl::x509::{X509, X509StoreContext};

    fn read(dir: &Path, f: &str) -> Result<Vec<u8>, String> {
        std::fs::read(dir.join(f)).map_err(|e| format!("{f}: {e}"))
    }

    fn cert(dir: &Path, f: &str) -> Result<X509, String> {
        X509::from_pem(&read(dir, f)?).map_err(|e| format!("{f}: not a PEM certificate ({e})"))
    }

    fn store(ca: &X509, f: &str) -> Result<X509Store, String> {
        let mut b = X509StoreBuilder::new().map_err(|e| e.to_string())?;
        b.add_cert(ca.clone()).map_err(|e| format!("{f}: {e}"))?;
        Ok(b.build())
    }

    /// The key must be one RustDDS reads: unencrypted PKCS#8, P-256 or RSA.
    fn key(dir: &Path) -> Result<PKey<Private>, String> {
        let pem = read(dir, "key.pem")?;
        if !String::from_utf8_lossy(&pem).contains("-----BEGIN PRIVATE KEY-----") {
            return Err("key.pem: not an unencrypted PKCS#8 key (BEGIN PRIVATE KEY), the only form RustDDS reads \
                        (openssl pkcs8 -topk8 -nocrypt converts one)"
                .into());
        }
        PKey::private_key_from_pem(&pem).map_err(|e| format!("key.pem: not a private key ({e})"))
    }

    /// A document's S/MIME signature verified against the permissions CA,
    /// which RustDDS checks with ECDSA P-256 only.
    fn document(dir: &Path, f: &str, ca: &X509) -> Result<(), String> {
        let (p7, content) = Pkcs7::from_smime(&read(dir, f)?)
            .map_err(|e| format!("{f}: not an S/MIME signed document ({e})"))?;
        let none = Stack::new().map_err(|e| e.to_string())?;
        let store = store(ca, "permissions_ca.cert.pem")?;
        p7.verify(&none, &store, content.as_deref(), None, Pkcs7Flags::empty())
            .map_err(|e| format!("{f}: its signature does not verify against permissions_ca.cert.pem (tampered, or signed by another CA): {e}"))
    }

    pub(super) fn check_files(dir: &Path) -> Result<(), String> {
        let id_ca = cert(dir, "identity_ca.cert.pem")?;
        let own = cert(dir, "cert.pem")?;
        let mut ctx = X509StoreContext::new().map_err(|e| e.to_string())?;
        let chain = Stack::new().map_err(|e| e.to_string())?;
        let store = store(&id_ca, "identity_ca.cert.pem")?;
        let verified = ctx
            .init(&store, &own, &chain, |c| {
                Ok(c.verify_cert()?.then_some(()).ok_or(c.error()))
            })
            .map_err(|e| e.to_string())?;
        if let Err(e) = verified {
            return Err(format!(
                "cert.pem: does not verify against identity_ca.cert.pem: {}",
                e.error_string()
            ));
        }
        let key = key(dir)?;
        let public = own.public_key().map_err(|e| format!("cert.pem: {e}"))?;
        if !public.public_eq(&key) {
            return Err("key.pem: not the private key of cert.pem".into());
        }
        let ok_key = match key.id() {
            Id::EC => key
                .ec_key()
                .is_ok_and(|k| k.group().curve_name() == Some(openssl::nid::Nid::X9_62_PRIME256V1)),
            Id::RSA => key.bits() == 2048,
            _ => false,
        };
        if !ok_key {
            return Err(
                "key.pem: RustDDS authenticates with EC P-256 or RSA-2048 keys only".into(),
            );
        }
        let perm_ca = cert(dir, "permissions_ca.cert.pem")?;
        if perm_ca.public_key().map(|k| k.id()).ok() != Some(Id::EC) {
            return Err("permissions_ca.cert.pem: RustDDS verifies the documents' signatures with ECDSA P-256 only; this CA's key is not EC".into());
        }
        document(dir, "governance.p7s", &perm_ca)?;
        document(dir, "permissions.p7s", &perm_ca)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on(enforce: bool) -> Switches {
        Switches {
            enable: Some("true".into()),
            strategy: enforce.then(|| "Enforce".into()),
            keystore: None,
            enclave_override: None,
        }
    }

    #[test]
    fn security_is_off_unless_enable_is_exactly_true() {
        for v in [None, Some("false"), Some("True"), Some("1")] {
            let sw = Switches {
                enable: v.map(Into::into),
                ..on(true)
            };
            assert_eq!(plan(&sw, "/", "n").expect("off"), Plan::Off, "{v:?}");
        }
    }

    #[test]
    fn enforce_refuses_what_permissive_warns_about() {
        let e = plan(&on(true), "/", "n").expect_err("enforce");
        let want = if cfg!(feature = "sros2") {
            "ROS_SECURITY_KEYSTORE"
        } else {
            "sros2"
        };
        assert!(e.to_string().contains(want), "{e}");
        let Plan::Fallback(w) = plan(&on(false), "/", "n").expect("permissive") else {
            panic!("not a fallback")
        };
        assert!(w.contains(want) && w.contains("NOT enabled"), "{w}");
    }

    #[cfg(feature = "sros2")]
    #[test]
    fn the_enclave_is_the_override_or_the_nodes_full_name() {
        let ks = std::env::temp_dir().join(format!("ls-sec-unit-{}", std::process::id()));
        std::fs::create_dir_all(ks.join("enclaves/trainer/n")).expect("dir");
        let sw = Switches {
            keystore: Some(ks.display().to_string()),
            ..on(true)
        };
        let e = plan(&sw, "/trainer", "n")
            .expect_err("empty enclave")
            .to_string();
        assert!(
            e.contains("enclave /trainer/n") && e.contains("identity_ca.cert.pem"),
            "{e}"
        );
        let sw = Switches {
            enclave_override: Some("/other".into()),
            ..sw
        };
        let e = plan(&sw, "/trainer", "n")
            .expect_err("no such enclave")
            .to_string();
        assert!(
            e.contains("no enclave /other") && e.contains("enclaves/other"),
            "{e}"
        );
        let sw = Switches {
            enclave_override: Some("rel".into()),
            ..sw
        };
        let e = plan(&sw, "/", "n").expect_err("relative").to_string();
        assert!(e.contains("ROS_SECURITY_ENCLAVE_OVERRIDE=rel"), "{e}");
        let _ = std::fs::remove_dir_all(&ks);
    }
}
