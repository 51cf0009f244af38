//! ROS 2 security (SROS2) end to end, inside a loopback-only network
//! namespace (scripts/netns-run): a keystore made by scripts/sros2-keystore,
//! the driver started with `ROS_SECURITY_ENABLE=true`,
//! `ROS_SECURITY_STRATEGY=Enforce` and `ROS_SECURITY_KEYSTORE`, and
//! - a peer with credentials (a RustDDS participant built here with
//!   ros2-client and the built-in plugins: the PyPI Cyclone DDS wheel ships no
//!   security plugin libraries) discovers the driver's topics, reads its
//!   Imu and calls `~/fire`, and the launch is acknowledged;
//! - an observer's credentials (subscribe only) read but cannot call;
//! - peers without credentials (a RustDDS participant, and Python Cyclone
//!   DDS: tests/peers/sros2_peer.py) see none of the topics, get no sample
//!   and no reply to `~/fire` — while against the same driver without
//!   security both get them (the control that shows they would);
//! - a tampered permissions file, a missing enclave, a build without the
//!   feature: refused at start under Enforce, naming the file or the
//!   variable; permissive: a warning and a start without security.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

/// The security switches of a secured driver with `keystore`.
fn secured(c: &mut Command, keystore: &Path, enforce: bool) {
    c.env("ROS_SECURITY_ENABLE", "true")
        .env("ROS_SECURITY_KEYSTORE", keystore)
        .env_remove("ROS_SECURITY_ENCLAVE_OVERRIDE");
    if enforce {
        c.env("ROS_SECURITY_STRATEGY", "Enforce");
    } else {
        c.env_remove("ROS_SECURITY_STRATEGY");
    }
}

/// `launchsim run` for `duration` in `domain`, ROS on, iceoryx2 and the
/// recorder off.
fn driver(domain: u16, duration: &str) -> Command {
    let mut c = launchsim();
    c.args([
        "run",
        "--no-rt",
        "--no-iceoryx",
        "--no-record",
        "--max-late",
        "100000",
        "--ros-decimation",
        "10",
        "--duration",
        duration,
    ])
    .env("ROS_DOMAIN_ID", domain.to_string())
    .env_remove("ROS_SECURITY_ENABLE");
    c
}

#[cfg(not(feature = "sros2"))]
#[test]
fn refuses_security_under_enforce_when_built_without_the_sros2_feature() {
    assert_loopback_only_namespace();
    let ks = temp_dir("sros2_nofeature");
    let mut c = driver(ros_domain("sros2_nofeature"), "200ms");
    secured(&mut c, &ks, true);
    let o = c.output().expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ROS_SECURITY_STRATEGY=Enforce") && err.contains("`sros2` feature"),
        "{err}"
    );
    let mut c = driver(ros_domain("sros2_nofeature"), "200ms");
    secured(&mut c, &ks, false);
    let o = c.output().expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("warning: ROS 2 security NOT enabled"), "{err}");
}

#[cfg(feature = "sros2")]
mod secured {
    use super::*;

    use std::path::PathBuf;
    use std::time::{Duration, Instant};

    use bridges::ros::msgs::{Imu, TriggerRequest, TriggerResponse};
    use ros2_client::dds::rustdds::{
        DomainParticipant, DomainParticipantBuilder, DomainParticipantSecurityConfigFiles,
    };
    use ros2_client::{
        Context, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile, ServiceMapping,
        ServiceTypeName,
    };
    use std::net::{IpAddr, Ipv4Addr};

    /// A keystore of this test with `enclaves` (scripts/sros2-keystore).
    fn keystore(test: &str, enclaves: &[&str]) -> PathBuf {
        let dir = temp_dir(test).join("keystore");
        let _ = std::fs::remove_dir_all(&dir);
        let o = Command::new(root().join("scripts/sros2-keystore"))
            .arg(&dir)
            .args(enclaves)
            .output()
            .expect("sros2-keystore");
        assert!(
            o.status.success(),
            "sros2-keystore: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        dir
    }

    /// A RustDDS participant on lo in `domain`, with the credentials of
    /// `enclave` (a directory) if given.
    fn participant(domain: u16, enclave: Option<&Path>) -> DomainParticipant {
        let mut b = DomainParticipantBuilder::new(domain)
            .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
        if let Some(e) = enclave {
            b = b.builtin_security(
                DomainParticipantSecurityConfigFiles::with_ros_default_names(e, String::new()),
            );
        }
        b.build().expect("participant")
    }

    fn node(p: DomainParticipant, name: &str) -> Node {
        Context::from_domain_participant(p)
            .expect("context")
            .new_node(
                NodeName::new("/", name).expect("name"),
                NodeOptions::new()
                    .enable_rosout(false)
                    .start_parameter_services(false),
            )
            .expect("node")
    }

    /// The remote writers (`W topic`) and readers (`R topic`) `p` has
    /// discovered.
    fn remote_topics(p: &DomainParticipant) -> Vec<String> {
        let mut t: Vec<String> = p
            .discovered_writers()
            .into_iter()
            .map(|w| format!("W {}", w.publication_topic_data.topic_name))
            .chain(
                p.discovered_readers()
                    .into_iter()
                    .map(|r| format!("R {}", r.subscription_topic_data.topic_name)),
            )
            .collect();
        t.sort();
        t.dedup();
        t
    }

    /// The driver's Imu writer and its `~/fire` request reader.
    const IMU: &str = "W rt/launchsim/truck/imu";
    const FIRE_REQUEST: &str = "R rq/launchsim/fireRequest";
    /// The endpoints of tests/peers/sros2_peer.py (unsecured: anyone sees them).
    const CYCLONE_PEER: [&str; 5] = [
        "R rt/launchsim/truck/imu",
        "R rt/launchsim/events",
        "R rt/diagnostics",
        "W rq/launchsim/fireRequest",
        "R rr/launchsim/fireReply",
    ];

    /// Waits up to `limit` for `p` to discover the driver's Imu writer and
    /// fire request reader: the topics it has found.
    fn discover(p: &DomainParticipant, limit: Duration) -> Vec<String> {
        let t0 = Instant::now();
        loop {
            let t = remote_topics(p);
            if (t.iter().any(|x| x == IMU) && t.iter().any(|x| x == FIRE_REQUEST))
                || t0.elapsed() > limit
            {
                return t;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// What a ros2-client peer got from the driver in `limit`.
    #[derive(Debug)]
    struct Got {
        imu: usize,
        replies: Vec<TriggerResponse>,
        /// Why the client could not be made (not allowed by security).
        client_refused: Option<String>,
    }

    /// Subscribes `~/truck/imu`, then calls `~/fire` (once the Imu flows, or
    /// after 2 s without), again every 3 s until it is answered.
    fn read_and_fire(node: &mut Node, limit: Duration) -> Got {
        let imu_t = node
            .create_topic(
                &Name::new("/launchsim/truck", "imu").expect("name"),
                MessageTypeName::new("sensor_msgs", "Imu"),
                &QosProfile::subscription_default().reliability_best_effort(),
            )
            .expect("topic");
        let imu_sub = node
            .create_subscription::<Imu>(&imu_t, None)
            .expect("subscription");
        let qos = QosProfile::publisher_default()
            .reliability_reliable(ros2_client::qos::WhenFull::Wait(Duration::from_millis(100)));
        let client = node.create_client::<TriggerRequest, TriggerResponse>(
            ServiceMapping::Cyclone,
            &Name::new("/launchsim", "fire").expect("name"),
            &ServiceTypeName::new("std_srvs", "Trigger"),
            qos.clone(),
            qos,
        );
        let (client, client_refused) = match client {
            Ok(c) => (Some(c), None),
            Err(e) => (None, Some(format!("{e:?}"))),
        };
        let mut got = Got {
            imu: 0,
            replies: Vec::new(),
            client_refused,
        };
        let t0 = Instant::now();
        let mut next_call = None;
        while t0.elapsed() < limit && got.replies.is_empty() {
            while let Ok(Some(_)) = imu_sub.take() {
                got.imu += 1;
            }
            let due = next_call.unwrap_or(if got.imu > 0 {
                Instant::now() + Duration::from_millis(300)
            } else {
                t0 + Duration::from_secs(2)
            });
            next_call = Some(due);
            if let Some(c) = &client {
                if Instant::now() >= due {
                    let _ = c.send_request(TriggerRequest::default());
                    next_call = Some(due + Duration::from_secs(3));
                }
                while let Ok(Some((_, r))) = c.receive_response() {
                    got.replies.push(r);
                }
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        got
    }

    /// The Python Cyclone DDS peer without credentials for `seconds`.
    fn cyclone_peer(domain: u16, seconds: &str) -> Guard {
        let mut c = python();
        c.arg(peer("sros2_peer.py"))
            .arg(seconds)
            .env("PYTHONPATH", peer(""))
            .env(
                "CYCLONEDDS_URI",
                format!("file://{}", peer("cyclonedds-lo.xml").display()),
            )
            .env("ROS_DOMAIN_ID", domain.to_string());
        spawn(c)
    }

    fn count(json: &str, key: &str) -> u64 {
        let pat = format!("\"{key}\": ");
        let i = json.find(&pat).unwrap_or_else(|| panic!("{key} in {json}")) + pat.len();
        json[i..]
            .split([',', '}'])
            .next()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("{key} in {json}"))
    }

    #[test]
    fn a_peer_with_credentials_fires_and_an_observer_reads_but_cannot() {
        assert_loopback_only_namespace();
        let test = "sros2_valid";
        let domain = ros_domain(test);
        let ks = keystore(test, &["/launchsim", "/console", "/watch=observer"]);
        let mut d = driver(domain, "20s");
        secured(&mut d, &ks, true);
        let mut drv = spawn(d);

        let console = participant(domain, Some(&ks.join("enclaves/console")));
        let topics = discover(&console, Duration::from_secs(15));
        assert!(
            topics.iter().any(|t| t == IMU) && topics.iter().any(|t| t == FIRE_REQUEST),
            "the secured peer did not discover the driver: {topics:?}"
        );
        let mut console = node(console, "console");
        let got = read_and_fire(&mut console, Duration::from_secs(12));
        if got.replies.is_empty() {
            // The driver's summary says whether the call arrived.
            let (_, o, e) = output(drv.take());
            panic!("{got:?}\n{o}\n{e}");
        }
        assert!(got.imu > 0, "{got:?}");
        assert_eq!(got.replies.len(), 1, "{got:?}");
        assert!(
            got.replies[0].success,
            "the fire was not acknowledged: {got:?}"
        );

        // The observer may subscribe, not publish: its request writer is
        // refused by its own permissions (and would be by the driver's).
        let watch = participant(domain, Some(&ks.join("enclaves/watch")));
        let mut watch = node(watch, "watch");
        let got = read_and_fire(&mut watch, Duration::from_secs(5));
        assert!(got.imu > 0, "the observer reads: {got:?}");
        let refused = got.client_refused.as_deref().unwrap_or("");
        assert!(
            refused.contains("security") && got.replies.is_empty(),
            "the observer must not be able to call ~/fire: {got:?}"
        );

        let _ = drv.0.as_mut().map(|c| c.kill());
        let (_, _, err) = output(drv.take());
        assert!(
            err.contains("ROS 2 security on: enclave /launchsim") && err.contains("Enforce"),
            "{err}"
        );
    }

    /// A driver (secured or not) and peers without credentials: what they got.
    fn unauthenticated_peers(test: &str, ks: Option<&Path>) -> (Vec<String>, Got, String) {
        let domain = ros_domain(test);
        let mut py = cyclone_peer(domain, "9");
        let mut d = driver(domain, "12s");
        if let Some(ks) = ks {
            secured(&mut d, ks, true);
        }
        let _drv = spawn(d);
        let plain = participant(domain, None);
        // Discovery of a secured participant takes ~1 s here: 6 s is ample.
        let topics = discover(&plain, Duration::from_secs(6));
        let mut plain = node(plain, "intruder");
        let got = read_and_fire(&mut plain, Duration::from_secs(5));
        let (ok, out, err) = output(py.take());
        assert!(ok, "cyclone peer: {out}{err}");
        (topics, got, out)
    }

    #[test]
    fn peers_without_credentials_see_no_topic_and_cannot_fire() {
        assert_loopback_only_namespace();
        // Control: the same peers against the driver without security.
        let (topics, got, py) = unauthenticated_peers("sros2_control", None);
        assert!(
            topics.iter().any(|t| t == IMU) && topics.iter().any(|t| t == FIRE_REQUEST),
            "{topics:?}"
        );
        assert!(got.imu > 0 && got.replies.len() == 1, "{got:?}");
        assert!(
            count(&py, "imu") > 0 && count(&py, "replies") > 0,
            "cyclone: {py}"
        );

        let ks = keystore("sros2_intruder", &["/launchsim"]);
        let (topics, got, py) = unauthenticated_peers("sros2_intruder", Some(&ks));
        let drivers: Vec<&String> = topics
            .iter()
            .filter(|t| !CYCLONE_PEER.contains(&t.as_str()))
            .collect();
        assert!(
            drivers.is_empty(),
            "an unauthenticated peer sees {drivers:?}"
        );
        assert!(got.imu == 0 && got.replies.is_empty(), "{got:?}");
        for k in ["imu", "events", "diagnostics", "replies"] {
            assert_eq!(
                count(&py, k),
                0,
                "cyclone without credentials got {k}: {py}"
            );
        }
        assert!(count(&py, "requests") > 10, "{py}");
    }

    /// Runs the driver briefly with `ks`: exit code and stderr.
    fn start(test: &str, ks: &Path, enforce: bool) -> (Option<i32>, String) {
        let mut c = driver(ros_domain(test), "300ms");
        secured(&mut c, ks, enforce);
        let o = c.output().expect("run");
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    }

    #[test]
    fn a_tampered_permissions_file_is_refused_at_start_naming_it() {
        assert_loopback_only_namespace();
        let test = "sros2_tampered";
        let ks = keystore(test, &["/launchsim"]);
        let p7s = ks.join("enclaves/launchsim/permissions.p7s");
        let text = std::fs::read_to_string(&p7s).expect("p7s");
        assert!(text.contains("<default>DENY</default>"));
        std::fs::write(
            &p7s,
            text.replace("<default>DENY</default>", "<default>ALLOW</default>"),
        )
        .expect("tamper");
        let (code, err) = start(test, &ks, true);
        assert_eq!(code, Some(1), "{err}");
        assert!(
            err.contains("ROS_SECURITY_STRATEGY=Enforce")
                && err.contains("enclave /launchsim")
                && err.contains("permissions.p7s: its signature does not verify")
                && !err.contains("panicked"),
            "{err}"
        );
        // Permissive: a warning naming the same, and a start without security.
        let (code, err) = start(test, &ks, false);
        assert_eq!(code, Some(0), "{err}");
        assert!(
            err.contains("warning: ROS 2 security NOT enabled")
                && err.contains("permissions.p7s")
                && !err.contains("security on"),
            "{err}"
        );
        // A key that is not the certificate's, a missing enclave, no keystore.
        let ks2 = keystore("sros2_tampered2", &["/launchsim", "/other"]);
        std::fs::copy(
            ks2.join("enclaves/other/key.pem"),
            ks2.join("enclaves/launchsim/key.pem"),
        )
        .expect("swap key");
        let (code, err) = start(test, &ks2, true);
        assert_eq!(code, Some(1), "{err}");
        assert!(
            err.contains("key.pem: not the private key of cert.pem"),
            "{err}"
        );
        std::fs::remove_dir_all(ks2.join("enclaves/launchsim")).expect("rm");
        let (code, err) = start(test, &ks2, true);
        assert_eq!(code, Some(1), "{err}");
        assert!(
            err.contains("no enclave /launchsim in the keystore"),
            "{err}"
        );
        let (code, err) = start(test, &ks2.join("nowhere"), true);
        assert_eq!(code, Some(1), "{err}");
        assert!(
            err.contains("ROS_SECURITY_KEYSTORE=") && err.contains("no such directory"),
            "{err}"
        );
        // The untouched keystore starts.
        let ks3 = keystore("sros2_tampered3", &["/launchsim"]);
        let (code, err) = start(test, &ks3, true);
        assert_eq!(code, Some(0), "{err}");
        assert!(
            err.contains("ROS 2 security on: enclave /launchsim"),
            "{err}"
        );
    }
}
