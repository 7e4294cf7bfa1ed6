//! Malformed URDF text gets an error naming the file (and the line when the parser knows it).

use std::path::Path;

#[test]
fn mismatched_tag_reports_file_and_line() {
    let text = "<robot name=\"x\">\n  <link name=\"a\">\n  </lnk>\n</robot>\n";
    let err = world::urdf::load_str(text, Path::new("bad.urdf")).expect_err("malformed");
    let msg = err.to_string();
    println!("{msg}");
    assert!(msg.starts_with("bad.urdf:3:3"), "{msg}");
}

#[test]
fn missing_file_is_io_error() {
    let err = world::urdf::load_file("/nonexistent/robot.urdf").expect_err("missing");
    assert!(err.to_string().contains("/nonexistent/robot.urdf"), "{err}");
}
