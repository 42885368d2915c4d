use super::*;
use std::path::PathBuf;
use ParameterValue as P;

fn parse(args: &[&str]) -> Result<RosArgs, ArgsError> {
    RosArgs::parse(args.iter().copied(), "ride_node")
}

fn ok(args: &[&str]) -> RosArgs {
    match parse(args) {
        Ok(a) => a,
        Err(e) => panic!("{args:?}: {e}"),
    }
}

struct TempFile(PathBuf);
impl TempFile {
    fn new(tag: &str, text: &str) -> TempFile {
        let path =
            std::env::temp_dir().join(format!("rosargs_test_{}_{tag}.yaml", std::process::id()));
        if let Err(e) = std::fs::write(&path, text) {
            panic!("cannot write {}: {e}", path.display());
        }
        TempFile(path)
    }
    fn path(&self) -> &str {
        self.0.to_str().unwrap_or_default()
    }
}
impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

#[test]
fn node_args_around_ros_args() {
    let a = ok(&[
        "cfg.yaml",
        "--verbose",
        "--ros-args",
        "-p",
        "x:=1",
        "--",
        "tail",
        "--ros-args",
        "--log-level",
        "info",
    ]);
    assert_eq!(a.node_args(), ["cfg.yaml", "--verbose", "tail"]);
    assert_eq!(a.log_levels(), ["info"]);
    assert_eq!(a.parameters("/").get("x"), Some(&P::Integer(1)));
    let a = ok(&["only", "own"]);
    assert_eq!(a.node_args(), ["only", "own"]);
    assert!(a.parameters("/").is_empty());
    assert_eq!(a.node_name(), "ride_node");
    assert_eq!(a.namespace(""), "/");
}

#[test]
fn param_values_are_yaml_scalars() {
    let a = ok(&[
        "--ros-args",
        "-p",
        "b:=true",
        "-p",
        "B:=True",
        "--param",
        "i:=-42",
        "-p",
        "f:=2.5",
        "-p",
        "e:=1e3",
        "-p",
        "s:=hello",
        "-p",
        "q:='7'",
        "-p",
        "y:=yes",
        "-p",
        "url:=http://h:1/x",
        "-p",
        "ia:=[1, 2]",
        "-p",
        "da:=[1, 2.5]",
        "-p",
        "sa:=[a, b]",
        "-p",
        "ba:=[true, false]",
        "-p",
        "nested.name:=3",
    ]);
    let p = a.parameters("/");
    let want = [
        ("b", P::Boolean(true)),
        ("B", P::Boolean(true)),
        ("i", P::Integer(-42)),
        ("f", P::Double(2.5)),
        ("e", P::Double(1000.0)),
        ("s", P::String("hello".into())),
        ("q", P::String("7".into())),
        ("y", P::String("yes".into())),
        ("url", P::String("http://h:1/x".into())),
        ("ia", P::IntegerArray(vec![1, 2])),
        ("da", P::DoubleArray(vec![1.0, 2.5])),
        ("sa", P::StringArray(vec!["a".into(), "b".into()])),
        ("ba", P::BooleanArray(vec![true, false])),
        ("nested.name", P::Integer(3)),
    ];
    for (k, v) in want {
        assert_eq!(p.get(k), Some(&v), "{k}");
    }
    assert_eq!(p.len(), 14);
}

#[test]
fn bad_params_name_the_argument() {
    let cases: [(&[&str], &str); 9] = [
        (&["--ros-args", "-p", "novalue"], "`novalue`"),
        (&["--ros-args", "-p", "x="], "`x=`"),
        (&["--ros-args", "-p", ":=3"], "empty parameter name"),
        (&["--ros-args", "-p", "x:="], "empty value"),
        (&["--ros-args", "-p", "x:={a: 1}"], "map"),
        (&["--ros-args", "-p", "x:=[1, a]"], "list elements"),
        (&["--ros-args", "-p", "x:=[]"], "empty list"),
        (&["--ros-args", "-p", "x y:=1"], "characters"),
        (&["--ros-args", "-p", "x:=18446744073709551615"], "int64"),
    ];
    for (args, want) in cases {
        match parse(args) {
            Err(e @ ArgsError::BadParam { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains(want), "{args:?}: {msg}");
                assert!(msg.contains(args[2]), "{args:?}: {msg}");
            }
            other => panic!("{args:?} gave {other:?}"),
        }
    }
}

#[test]
fn missing_values_and_unknown_args() {
    for flag in [
        "-p",
        "--param",
        "-r",
        "--remap",
        "--params-file",
        "--log-level",
        "--enclave",
    ] {
        match parse(&["--ros-args", flag]) {
            Err(ArgsError::MissingValue { flag: f }) => assert_eq!(f, flag),
            other => panic!("{flag}: {other:?}"),
        }
    }
    match parse(&["--ros-args", "--bogus"]) {
        Err(e @ ArgsError::UnknownRosArg { .. }) => assert!(e.to_string().contains("--bogus")),
        other => panic!("{other:?}"),
    }
    // A bare rule (ROS 1 / pre-Dashing style) is not accepted inside --ros-args.
    assert!(matches!(
        parse(&["--ros-args", "a:=b"]),
        Err(ArgsError::UnknownRosArg { .. })
    ));
    // ... but outside it is just a node argument.
    assert_eq!(ok(&["a:=b"]).node_args(), ["a:=b"]);
}

#[test]
fn log_level_and_other_flags_are_kept() {
    let a = ok(&[
        "--ros-args",
        "--log-level",
        "DEBUG",
        "--log-level",
        "rcl:=warn",
        "--enclave",
        "/e",
        "--disable-stdout-logs",
    ]);
    assert_eq!(a.log_levels(), ["DEBUG", "rcl:=warn"]);
    assert_eq!(
        a.other_ros_args(),
        ["--enclave", "/e", "--disable-stdout-logs"]
    );
    assert_eq!(a.enclave(), Some("/e"));
    let b = ok(&["--ros-args", "--log-file-name", "-e", "-e", "/last"]);
    assert_eq!(
        b.enclave(),
        Some("/last"),
        "a value spelled -e is not the flag"
    );
    for bad in ["loud", ":=info", "x:=loud"] {
        match parse(&["--ros-args", "--log-level", bad]) {
            Err(e @ ArgsError::BadLogLevel { .. }) => assert!(e.to_string().contains(bad)),
            other => panic!("{bad}: {other:?}"),
        }
    }
}

#[test]
fn params_file_layouts_and_precedence() {
    let f = TempFile::new(
        "layout",
        "/**:\n  ros__parameters:\n    shared: 1\n    over: wildcard\n    excitation:\n      lr_coherence: 0.5\n      lines: [1, 2, 3]\n\
         /ride/ride_node:\n  ros__parameters:\n    over: exact\n    only_exact: true\n\
         other_node:\n  ros__parameters:\n    shared: 99\n\
         ride:\n  ride_node:\n    ros__parameters:\n      nested_ns: yes_nested\n\
         /*/ride_node:\n  ros__parameters:\n    star: 5\n    over: star\n",
    );
    let a = ok(&["--ros-args", "-r", "__ns:=/ride", "--params-file", f.path()]);
    let p = a.parameters("/");
    assert_eq!(p.get("shared"), Some(&P::Integer(1)));
    assert_eq!(
        p.get("over"),
        Some(&P::String("exact".into())),
        "exact beats wildcards"
    );
    assert_eq!(p.get("only_exact"), Some(&P::Boolean(true)));
    assert_eq!(p.get("excitation.lr_coherence"), Some(&P::Double(0.5)));
    assert_eq!(
        p.get("excitation.lines"),
        Some(&P::IntegerArray(vec![1, 2, 3]))
    );
    assert_eq!(p.get("nested_ns"), Some(&P::String("yes_nested".into())));
    assert_eq!(p.get("star"), Some(&P::Integer(5)));
    // Without the namespace only the wildcard `/**` applies (not `/*/ride_node`).
    let b = ok(&["--ros-args", "--params-file", f.path()]);
    let p = b.parameters("/");
    assert_eq!(p.get("over"), Some(&P::String("wildcard".into())));
    assert_eq!(p.get("star"), None);
    // A node-name key without a slash is a root-namespace node.
    let c = RosArgs::parse(["--ros-args", "--params-file", f.path()], "other_node")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.parameters("/").get("shared"), Some(&P::Integer(99)));
    // Files in order, then -p (even when given first), then node-prefixed -p.
    let g = TempFile::new("second", "/**:\n  ros__parameters:\n    shared: 2\n");
    let d = ok(&[
        "--ros-args",
        "-p",
        "/ride/ride_node:over:=prefixed",
        "-p",
        "over:=cli",
        "-p",
        "shared:=3",
        "--params-file",
        f.path(),
        "--params-file",
        g.path(),
    ]);
    let p = d.parameters("/ride");
    assert_eq!(p.get("over"), Some(&P::String("prefixed".into())));
    assert_eq!(p.get("shared"), Some(&P::Integer(3)));
    let e = ok(&[
        "--ros-args",
        "--params-file",
        f.path(),
        "--params-file",
        g.path(),
    ]);
    assert_eq!(e.parameters("/").get("shared"), Some(&P::Integer(2)));
    assert_eq!(e.params_files().len(), 2);
    // A node-prefixed -p for another node does not apply; a bare name is a root-namespace
    // node (as in rclcpp), so it does not reach /ride/ride_node either.
    let h = ok(&[
        "--ros-args",
        "-p",
        "someone_else:x:=1",
        "-p",
        "ride_node:y:=2",
    ]);
    assert_eq!(h.parameters("/").len(), 1);
    assert_eq!(h.parameters("/").get("y"), Some(&P::Integer(2)));
    assert!(h.parameters("/ride").is_empty());
}

#[test]
fn node_and_namespace_remaps() {
    let a = ok(&["--ros-args", "-r", "__ns:=/x", "-r", "__node:=y"]);
    assert_eq!(a.node_name(), "y");
    assert_eq!(a.namespace("/"), "/x");
    assert_eq!(a.fully_qualified_name("/"), "/x/y");
    assert_eq!(a.remap_topic("speed", "/"), "/x/speed");
    assert_eq!(a.remap_topic("speed", "/x"), "/x/speed");
    assert_eq!(a.remap_topic("~/foo", "/"), "/x/y/foo");
    // __name is accepted; the first applicable rule wins; node prefixes filter.
    let b = ok(&[
        "--ros-args",
        "-r",
        "other:__node:=no",
        "-r",
        "ride_node:__name:=first",
        "-r",
        "__node:=second",
    ]);
    assert_eq!(b.node_name(), "first");
    let c = ok(&["--ros-args", "-r", "__ns:=/"]);
    assert_eq!(c.namespace("/default"), "/");
    assert_eq!(ok(&[]).namespace("relative_ns/"), "/relative_ns");
}

#[test]
fn topic_remaps() {
    let a = ok(&[
        "--ros-args",
        "-r",
        "__ns:=/x",
        "-r",
        "speed:=/train/speed",
        "-r",
        "/x/load:=weight",
        "-r",
        "~/state:=status",
        "-r",
        "speed:=/never",
        "-r",
        "other:comfort:=/nope",
        "-r",
        "ride_node:comfort:=/before_rename",
    ]);
    // Relative `from` is resolved in the node namespace before matching.
    assert_eq!(a.remap_topic("speed", "/"), "/train/speed");
    assert_eq!(a.remap_topic("/x/speed", "/"), "/train/speed");
    // Relative `to` is resolved too.
    assert_eq!(a.remap_topic("load", "/"), "/x/weight");
    assert_eq!(a.remap_topic("~/state", "/"), "/x/status");
    assert_eq!(a.remap_topic("/x/ride_node/state", "/"), "/x/status");
    // Rules for other nodes do not apply; a rule for our name does.
    assert_eq!(a.remap_topic("comfort", "/"), "/before_rename");
    // No rule: plain resolution.
    assert_eq!(a.remap_topic("modes", "/"), "/x/modes");
    // A node-prefixed topic rule matches the node's name after __node.
    let b = ok(&[
        "--ros-args",
        "-r",
        "__node:=renamed",
        "-r",
        "renamed:a:=b",
        "-r",
        "ride_node:c:=d",
    ]);
    assert_eq!(b.remap_topic("a", "/"), "/b");
    assert_eq!(b.remap_topic("c", "/"), "/c");
}

#[test]
fn bad_remaps_name_the_argument() {
    let cases = [
        "noassign",
        ":=b",
        "a:=",
        "__ns:=relative",
        "__ns:=/bad//ns",
        "__node:=bad/name",
        "a:=b:c",
        "bad-node:a:=b",
        "a b:=c",
        "1abc:=x",
        "a:=/trailing/",
        "a:=x~",
    ];
    for arg in cases {
        match parse(&["--ros-args", "-r", arg]) {
            Err(e @ ArgsError::BadRemap { .. }) => assert!(e.to_string().contains(arg), "{e}"),
            other => panic!("{arg}: {other:?}"),
        }
    }
}
