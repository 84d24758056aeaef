//! Every malformed or unsupported URDF gives `Err(Error::Urdf)` naming the problem; none
//! panics.

use swarmik::model::urdf;
use swarmik::Error;

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#
    )
}

fn robot(links: &[&str], joints: &[String]) -> String {
    let mut s = String::from(r#"<robot name="bad">"#);
    for l in links {
        s += &format!(r#"<link name="{l}"/>"#);
    }
    for j in joints {
        s += j;
    }
    s + "</robot>"
}

/// A valid two-joint chain b -> l1 -> t.
fn good() -> String {
    robot(
        &["b", "l1", "t"],
        &[
            joint("q1", "revolute", "b", "l1", LIMIT),
            joint("q2", "revolute", "l1", "t", LIMIT),
        ],
    )
}

fn expect_err(text: &str, base: &str, tips: &[&str], words: &[&str]) {
    match urdf::from_str(text, base, tips) {
        Ok(_) => panic!("expected an error mentioning {words:?}"),
        Err(Error::Urdf(m)) => {
            for w in words {
                assert!(m.contains(w), "message `{m}` does not mention `{w}`");
            }
        }
        Err(other) => panic!("expected Error::Urdf, got {other:?}"),
    }
}

#[test]
fn the_valid_reference_loads() {
    let r = urdf::from_str(&good(), "b", &["t"]).expect("valid");
    assert_eq!(r.dof(), 2);
}

#[test]
fn parse_errors() {
    expect_err("<robot name=\"x\"><link name=", "b", &["t"], &["parse"]);
    expect_err("not xml at all", "b", &["t"], &["parse"]);
    let bad_number = good().replace(r#"lower="-1""#, r#"lower="minus one""#);
    expect_err(&bad_number, "b", &["t"], &["parse"]);
}

#[test]
fn missing_links() {
    expect_err(
        &good(),
        "nope",
        &["t"],
        &["base link `nope`", "not in the URDF"],
    );
    expect_err(
        &good(),
        "b",
        &["nope"],
        &["tip link `nope`", "not in the URDF"],
    );
    let dangling = robot(&["b", "t"], &[joint("q1", "revolute", "b", "ghost", LIMIT)]);
    expect_err(
        &dangling,
        "b",
        &["t"],
        &["q1", "missing child link `ghost`"],
    );
    let dangling = robot(&["b", "t"], &[joint("q1", "revolute", "ghost", "t", LIMIT)]);
    expect_err(&dangling, "b", &["t"], &["missing parent link `ghost`"]);
}

#[test]
fn closed_loops() {
    let two_parents = robot(
        &["b", "l1", "t"],
        &[
            joint("q1", "revolute", "b", "l1", LIMIT),
            joint("q2", "revolute", "l1", "t", LIMIT),
            joint("q3", "revolute", "b", "t", LIMIT),
        ],
    );
    expect_err(
        &two_parents,
        "b",
        &["t"],
        &["link `t` has two parents", "q2", "q3", "loops"],
    );
    let cycle = robot(
        &["b", "l1", "l2", "t"],
        &[
            joint("q1", "revolute", "l1", "l2", LIMIT),
            joint("q2", "revolute", "l2", "l1", LIMIT),
            joint("q3", "revolute", "b", "t", LIMIT),
        ],
    );
    expect_err(&cycle, "b", &["t"], &["cycle"]);
    let self_loop = robot(&["b", "t"], &[joint("q1", "revolute", "t", "t", LIMIT)]);
    expect_err(&self_loop, "b", &["t"], &["to itself"]);
}

#[test]
fn tips_not_below_the_base() {
    // t is above l1, not below it.
    expect_err(
        &good(),
        "l1",
        &["b"],
        &["tip link `b` is not below base link `l1`"],
    );
    // A separate tree.
    let mut text = good();
    text = text.replace("</robot>", r#"<link name="x"/><link name="y"/></robot>"#);
    text = text.replace(
        "</robot>",
        &(joint("qx", "revolute", "x", "y", LIMIT) + "</robot>"),
    );
    expect_err(
        &text,
        "b",
        &["y"],
        &["tip link `y` is not below base link `b`"],
    );
    expect_err(&good(), "b", &["b"], &["base link itself"]);
    expect_err(&good(), "b", &[], &["no tip"]);
}

#[test]
fn duplicate_tips_and_names() {
    expect_err(&good(), "b", &["t", "t"], &["tip link `t` is given twice"]);
    let dup_link = robot(
        &["b", "t", "t"],
        &[joint("q1", "revolute", "b", "t", LIMIT)],
    );
    expect_err(&dup_link, "b", &["t"], &["duplicate link name `t`"]);
    let dup_joint = robot(
        &["b", "l1", "t"],
        &[
            joint("q1", "revolute", "b", "l1", LIMIT),
            joint("q1", "revolute", "l1", "t", LIMIT),
        ],
    );
    expect_err(&dup_joint, "b", &["t"], &["duplicate joint name `q1`"]);
}

#[test]
fn unsupported_joint_kinds() {
    for kind in ["floating", "planar", "spherical"] {
        let text = robot(&["b", "t"], &[joint("q1", kind, "b", "t", LIMIT)]);
        expect_err(&text, "b", &["t"], &["q1", kind, "not supported"]);
    }
    let mimic = robot(
        &["b", "l1", "t"],
        &[
            joint("q1", "revolute", "b", "l1", LIMIT),
            joint(
                "q2",
                "revolute",
                "l1",
                "t",
                &format!(r#"{LIMIT}<mimic joint="q1" multiplier="2"/>"#),
            ),
        ],
    );
    expect_err(&mimic, "b", &["t"], &["q2", "mimic", "not supported"]);
    // Only fixed joints: nothing to solve for.
    let fixed = robot(&["b", "t"], &[joint("f", "fixed", "b", "t", "")]);
    expect_err(&fixed, "b", &["t"], &["no revolute"]);
}

#[test]
fn unsupported_kinds_off_the_path_are_ignored() {
    let text = good().replace(
        "</robot>",
        &(r#"<link name="free"/>"#.to_string()
            + &joint("float", "floating", "b", "free", "")
            + "</robot>"),
    );
    assert_eq!(urdf::from_str(&text, "b", &["t"]).expect("valid").dof(), 2);
}

#[test]
fn limits() {
    for kind in ["revolute", "prismatic"] {
        let text = robot(&["b", "t"], &[joint("q1", kind, "b", "t", "")]);
        expect_err(&text, "b", &["t"], &[kind, "q1", "no limits"]);
    }
    let reversed = robot(
        &["b", "t"],
        &[joint(
            "q1",
            "revolute",
            "b",
            "t",
            r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
        )],
    );
    expect_err(&reversed, "b", &["t"], &["q1", "invalid limits"]);
    let infinite = robot(
        &["b", "t"],
        &[joint(
            "q1",
            "prismatic",
            "b",
            "t",
            r#"<limit lower="-inf" upper="1" effort="1" velocity="1"/>"#,
        )],
    );
    expect_err(&infinite, "b", &["t"], &["q1", "invalid limits"]);
    // Continuous joints need none.
    let cont = robot(&["b", "t"], &[joint("q1", "continuous", "b", "t", "")]);
    let r = urdf::from_str(&cont, "b", &["t"]).expect("valid");
    assert_eq!(r.joints()[0].lower, -std::f64::consts::PI);
    assert_eq!(r.joints()[0].upper, std::f64::consts::PI);
}

#[test]
fn zero_and_non_finite_axes_and_origins() {
    let zero = robot(
        &["b", "t"],
        &[joint(
            "q1",
            "revolute",
            "b",
            "t",
            &format!(r#"<axis xyz="0 0 0"/>{LIMIT}"#),
        )],
    );
    expect_err(&zero, "b", &["t"], &["q1", "zero axis"]);
    let nan = robot(
        &["b", "t"],
        &[joint(
            "q1",
            "revolute",
            "b",
            "t",
            &format!(r#"<axis xyz="NaN 0 1"/>{LIMIT}"#),
        )],
    );
    expect_err(&nan, "b", &["t"], &["q1", "non-finite axis"]);
    let origin = robot(
        &["b", "t"],
        &[joint(
            "q1",
            "revolute",
            "b",
            "t",
            &format!(r#"<origin xyz="inf 0 0"/>{LIMIT}"#),
        )],
    );
    expect_err(&origin, "b", &["t"], &["q1", "non-finite origin"]);
}

#[test]
fn file_errors_name_the_file() {
    match urdf::from_file("/definitely/not/here.urdf", "b", &["t"]) {
        Err(Error::Io { path, .. }) => assert!(path.contains("not/here.urdf")),
        other => panic!("expected Error::Io, got {other:?}"),
    }
    let dir = std::env::temp_dir().join(format!("swarmik_urdf_err_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("bad.urdf");
    std::fs::write(&file, good()).expect("write");
    match urdf::from_file(&file, "b", &["zzz"]) {
        Err(Error::Urdf(m)) => {
            assert!(m.contains("bad.urdf") && m.contains("zzz"), "{m}")
        }
        other => panic!("expected Error::Urdf, got {other:?}"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}
