//! Prints the CDR bytes of fixed values of every wrt_msgs type, for `tests/ros/` to compare with
//! rclpy's, and decodes bytes rclpy made.
//!
//! ```text
//! cdr_dump                      # one line per value: TYPE_NAME <TAB> LABEL <TAB> HEX
//! cdr_dump decode TYPE_NAME HEX # decodes HEX as TYPE_NAME and prints it re-encoded
//! cdr_dump schemas              # one line per type: TYPE_NAME <TAB> HEX of its rosbag2 schema
//! cdr_dump hashes               # one line per type and service: TYPE_NAME <TAB> RIHS01 hash
//! ```
//! Labels: `sample` (the rule of `wrt_msgs::sample`, for every type), `default` (every type) and
//! `example` (hand-made values of the types the project publishes, built the same way in
//! `tests/ros/test_cdr.py`).

#![warn(missing_docs)]

use std::process::ExitCode;

#[allow(dead_code)] // shared with ros2_peer, which uses only some values
mod values;

use wrt_msgs::{RosType, for_each_type, from_cdr, sample::sample, to_cdr};

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(text: &str) -> Option<Vec<u8>> {
    if !text.len().is_multiple_of(2) {
        return None;
    }
    (0..text.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(text.get(i..i + 2)?, 16).ok())
        .collect()
}

fn line<T: RosType>(label: &str, value: &T) -> String {
    let bytes = to_cdr(value).unwrap_or_else(|e| panic!("{e}"));
    format!("{}\t{label}\t{}", T::TYPE_NAME, hex(&bytes))
}

fn example_lines() -> Vec<String> {
    let e = values::examples();
    vec![
        line("example", &e.contact),
        line("example", &e.command),
        line("example", &e.belief),
        line("example", &e.status),
        line("example", &e.joints),
        line("example", &e.pose),
        line("example", &e.markers),
    ]
}

fn decode(type_name: &str, hex_text: &str) -> Result<String, String> {
    let bytes = unhex(hex_text).ok_or_else(|| format!("'{hex_text}' is not hex"))?;
    macro_rules! try_type {
        ($t:ty) => {
            if <$t>::TYPE_NAME == type_name {
                let v: $t = from_cdr(&bytes).map_err(|e| e.to_string())?;
                return Ok(hex(&to_cdr(&v).map_err(|e| e.to_string())?));
            }
        };
    }
    for_each_type!(try_type);
    Err(format!("unknown type '{type_name}'"))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => {
            macro_rules! dump {
                ($t:ty) => {
                    println!("{}", line("sample", &sample::<$t>()));
                    println!("{}", line("default", &<$t>::default()));
                };
            }
            for_each_type!(dump);
            for l in example_lines() {
                println!("{l}");
            }
            ExitCode::SUCCESS
        }
        [cmd] if cmd == "schemas" => {
            for e in wrt_msgs::TYPES {
                println!("{}\t{}", e.type_name, hex(e.schema.as_bytes()));
            }
            ExitCode::SUCCESS
        }
        [cmd] if cmd == "hashes" => {
            for e in wrt_msgs::TYPES {
                println!("{}\t{}", e.type_name, e.type_hash);
            }
            for e in wrt_msgs::SERVICES {
                println!("{}\t{}", e.type_name, e.type_hash);
            }
            for e in wrt_msgs::ACTIONS {
                for (suffix, hash) in e.type_hashes.parts() {
                    println!("{}{suffix}\t{hash}", e.type_name);
                }
            }
            ExitCode::SUCCESS
        }
        [cmd, ty, h] if cmd == "decode" => match decode(ty, h) {
            Ok(out) => {
                println!("{out}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("cdr_dump: {e}");
                ExitCode::FAILURE
            }
        },
        _ => {
            eprintln!(
                "usage: cdr_dump | cdr_dump decode TYPE_NAME HEX | cdr_dump schemas | cdr_dump hashes"
            );
            ExitCode::from(2)
        }
    }
}
