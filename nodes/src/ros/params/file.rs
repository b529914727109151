//! Params files: which sections apply to a node, flattened to `(name, value)` layers.

use std::path::Path;

use ros2_client::ParameterValue;

use super::value::{Yaml, to_parameter};
use crate::{Error, Result};

/// Whether a params-file node key matches a node's fully qualified name.
///
/// # Example
/// ```
/// use wrt_nodes::ros::params::key_matches;
/// assert!(key_matches("/**", "/wrt/belief_estimator"));
/// assert!(key_matches("/**/belief_estimator", "/belief_estimator"));
/// assert!(key_matches("/*/belief_estimator", "/wrt/belief_estimator"));
/// assert!(key_matches("belief_estimator", "/belief_estimator"));
/// assert!(!key_matches("/belief_estimator", "/wrt/belief_estimator"));
/// ```
pub fn key_matches(key: &str, node_fqn: &str) -> bool {
    let segs = |s: &str| -> Vec<String> {
        s.split('/')
            .filter(|p| !p.is_empty())
            .map(str::to_owned)
            .collect()
    };
    let (k, n) = (segs(key), segs(node_fqn));
    glob(&k, &n)
}

fn glob(k: &[String], n: &[String]) -> bool {
    match k.split_first() {
        None => n.is_empty(),
        Some((first, rest)) if first == "**" => (0..=n.len()).any(|i| glob(rest, &n[i..])),
        Some((first, rest)) => match n.split_first() {
            Some((nf, nrest)) => (first == "*" || first == nf) && glob(rest, nrest),
            None => false,
        },
    }
}

/// The parameters a params file gives the node `node_fqn`, in file order.
///
/// # Errors
/// [`ErrorKind::ParamsFile`](crate::ErrorKind::ParamsFile) naming the file and the offending key
/// when the text is not YAML, the top level is not a map, a node section has no
/// `ros__parameters` map, or a value is not a parameter value.
pub fn params_from_yaml(
    path: &str,
    text: &str,
    node_fqn: &str,
) -> Result<Vec<(String, ParameterValue)>> {
    let y: Yaml = serde_saphyr::from_str(text)
        .map_err(|e| Error::params_file(path, format!("not YAML: {e}")))?;
    let Yaml::Map(top) = y else {
        if y == Yaml::Null {
            return Ok(vec![]);
        }
        return Err(Error::params_file(
            path,
            "the top level must be a map of node names",
        ));
    };
    let mut out = Vec::new();
    for (key, section) in &top {
        sections(path, key, section, node_fqn, &mut out)?;
    }
    Ok(out)
}

/// Walks nested node keys down to their `ros__parameters` maps.
fn sections(
    path: &str,
    key: &str,
    section: &Yaml,
    node_fqn: &str,
    out: &mut Vec<(String, ParameterValue)>,
) -> Result<()> {
    let Yaml::Map(entries) = section else {
        return Err(Error::params_file(
            path,
            format!("{key}: must be a map holding ros__parameters"),
        ));
    };
    for (k, v) in entries {
        if k == "ros__parameters" {
            let Yaml::Map(_) = v else {
                return Err(Error::params_file(
                    path,
                    format!("{key}.ros__parameters: must be a map"),
                ));
            };
            if key_matches(key, node_fqn) {
                flatten(path, key, "", v, out)?;
            }
        } else {
            sections(
                path,
                &format!("{}/{k}", key.trim_end_matches('/')),
                v,
                node_fqn,
                out,
            )?;
        }
    }
    Ok(())
}

fn flatten(
    path: &str,
    key: &str,
    prefix: &str,
    v: &Yaml,
    out: &mut Vec<(String, ParameterValue)>,
) -> Result<()> {
    match v {
        Yaml::Map(entries) => {
            for (k, v) in entries {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(path, key, &name, v, out)?;
            }
            Ok(())
        }
        other => {
            let value = to_parameter(other)
                .map_err(|e| Error::params_file(path, format!("{key}: parameter {prefix}: {e}")))?;
            out.push((prefix.to_owned(), value));
            Ok(())
        }
    }
}

/// Reads a params file (see the module docs) for the node `node_fqn`.
///
/// # Errors
/// [`ErrorKind::ParamsFile`](crate::ErrorKind::ParamsFile) when the file cannot be read, and as
/// [`params_from_yaml`].
pub fn read_params_file(path: &Path, node_fqn: &str) -> Result<Vec<(String, ParameterValue)>> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::params_file(&shown, e))?;
    params_from_yaml(&shown, &text, node_fqn)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;
    use ParameterValue as V;

    const FILE: &str = r#"
/**:
  ros__parameters:
    frame_id: base
    max_markers: 10
/**/belief_estimator:
  ros__parameters:
    max_markers: 20
    grid:
      x: 1
      names: [a, b]
/wrt/belief_estimator:
  ros__parameters:
    only_wrt: true
/other/belief_estimator:
  ros__parameters:
    only_other: true
wrt:
  belief_estimator:
    ros__parameters:
      nested: 2.5
"#;

    #[test]
    fn file_sections_match_by_name_in_file_order() {
        let got = params_from_yaml("f.yaml", FILE, "/wrt/belief_estimator").unwrap();
        assert_eq!(
            got,
            [
                ("frame_id".into(), V::String("base".into())),
                ("max_markers".into(), V::Integer(10)),
                ("max_markers".into(), V::Integer(20)),
                ("grid.x".into(), V::Integer(1)),
                (
                    "grid.names".into(),
                    V::StringArray(vec!["a".into(), "b".into()])
                ),
                ("only_wrt".into(), V::Boolean(true)),
                ("nested".into(), V::Double(2.5)),
            ]
        );
        let root = params_from_yaml("f.yaml", FILE, "/belief_estimator").unwrap();
        assert_eq!(root.len(), 5);
        let other = params_from_yaml("f.yaml", FILE, "/x/other_node").unwrap();
        assert_eq!(other.len(), 2);
    }

    #[test]
    fn keys_glob_like_rcl() {
        assert!(key_matches("/**", "/a"));
        assert!(key_matches("/**", "/a/b/c"));
        assert!(key_matches("/**/c", "/a/b/c"));
        assert!(key_matches("/*/*/c", "/a/b/c"));
        assert!(!key_matches("/*/c", "/a/b/c"));
        assert!(key_matches("/a/*", "/a/b"));
        assert!(!key_matches("/a/b", "/a/b/c"));
        assert!(!key_matches("/a/b/c/d", "/a/b/c"));
    }

    fn file_err(text: &str) -> String {
        let e = params_from_yaml("bad.yaml", text, "/n").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::ParamsFile);
        let s = e.to_string();
        assert!(s.contains("bad.yaml"), "{s}");
        s
    }

    #[test]
    fn bad_files_are_named() {
        assert!(file_err("[1, 2]").contains("top level"));
        assert!(file_err("n: 3").contains("n: must be a map"));
        assert!(file_err("n:\n  ros__parameters: 3").contains("n.ros__parameters"));
        assert!(file_err("n:\n  ros__parameters:\n    a: [1, x]").contains("parameter a"));
        assert!(file_err("n:\n  ros__parameters:\n    a: ~").contains("parameter a"));
        assert!(file_err("n: [\n").contains("not YAML"));
        assert!(params_from_yaml("e.yaml", "", "/n").unwrap().is_empty());
        let e = read_params_file(Path::new("/nonexistent/p.yaml"), "/n").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::ParamsFile);
        assert!(e.to_string().contains("/nonexistent/p.yaml"), "{e}");
    }
}
