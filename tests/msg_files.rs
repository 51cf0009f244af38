//! The interface package's .msg files (ros2/launchsim_msgs) list the same
//! fields, in the same order and of the same types, as the Cyclone DDS peer
//! types (tests/peers/ros_types.py) that tests/ros_e2e.rs decodes the
//! driver's messages with; so a ROS 2 node built against the package reads
//! what launchsim sends.

mod common;

fn msg_fields(path: &str) -> Vec<(String, String)> {
    let text = common::read(&common::root().join(path));
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter(|l| !l.is_empty() && !l.contains('='))
        .map(|l| {
            let mut p = l.split_whitespace();
            let ty = p.next().expect("type").to_string();
            let name = p.next().expect("name").to_string();
            (name, ty)
        })
        .collect()
}

fn py_fields(class: &str) -> Vec<(String, String)> {
    let text = common::read(&common::peer("ros_types.py"));
    let start = text
        .find(&format!("class {class}("))
        .unwrap_or_else(|| panic!("class {class}"));
    text[start..]
        .lines()
        .skip(1)
        .take_while(|l| l.starts_with("    ") || l.trim().is_empty())
        .filter_map(|l| l.trim().split_once(": "))
        .map(|(n, t)| (n.to_string(), t.to_string()))
        .collect()
}

fn idl_of(ros: &str) -> String {
    match ros {
        "uint8" | "uint32" | "uint64" | "int64" | "float64" => ros.to_string(),
        "bool" => "bool".into(),
        "string" => "str".into(),
        "int64[]" => "sequence[int64]".into(),
        "std_msgs/Header" => "Header".into(),
        other => panic!("type {other} not mapped"),
    }
}

#[test]
fn launch_command_and_event_match_the_wire_types() {
    for (file, class) in [
        ("ros2/launchsim_msgs/msg/LaunchCommand.msg", "LaunchCommand"),
        ("ros2/launchsim_msgs/msg/LaunchEvent.msg", "LaunchEvent"),
    ] {
        let msg: Vec<(String, String)> = msg_fields(file)
            .into_iter()
            .map(|(n, t)| (n, idl_of(&t)))
            .collect();
        assert_eq!(msg, py_fields(class), "{file}");
    }
}

#[test]
fn the_package_declares_its_messages() {
    let cmake = common::read(&common::root().join("ros2/launchsim_msgs/CMakeLists.txt"));
    let pkg = common::read(&common::root().join("ros2/launchsim_msgs/package.xml"));
    assert!(
        cmake.contains("\"msg/LaunchCommand.msg\"") && cmake.contains("\"msg/LaunchEvent.msg\"")
    );
    assert!(pkg.contains("<name>launchsim_msgs</name>"));
    assert!(pkg.contains("rosidl_interface_packages"));
}
