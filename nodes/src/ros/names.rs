//! Node, namespace and topic names: expansion (`~`, relative names) and remapping, as rcl does.

use super::args::Remap;
use crate::{Error, Result};

/// The names of one node: its namespace, its base name and the remap rules that apply to it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Names {
    namespace: String,
    node: String,
    remaps: Vec<Remap>,
}

/// Checks the segments of a name: `[A-Za-z0-9_]`, none empty, none starting with a digit.
fn check_segments(whole: &str, body: &str) -> Result<()> {
    for seg in body.split('/') {
        let ok = !seg.is_empty()
            && seg.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !seg.starts_with(|c: char| c.is_ascii_digit());
        if !ok {
            return Err(Error::name(
                whole,
                format!(
                    "segment {seg:?} must be non-empty, of A-Z a-z 0-9 _ only, not starting with a digit"
                ),
            ));
        }
    }
    Ok(())
}

/// Checks that `name` is an absolute, fully expanded topic name such as `/wam/joint_states`:
/// a leading `/`, no empty or trailing segment, each segment as [`Names::expand`] requires.
///
/// # Errors
/// [`ErrorKind::Name`](crate::ErrorKind::Name) naming `name`.
///
/// # Example
/// ```
/// use wrt_nodes::ros::names::check_absolute;
/// assert!(check_absolute("/wam/joint_states").is_ok());
/// assert!(check_absolute("wam/joint_states").is_err());
/// ```
pub fn check_absolute(name: &str) -> Result<()> {
    let Some(body) = name.strip_prefix('/') else {
        return Err(Error::name(
            name,
            "expected an absolute name such as /wam/joint_states",
        ));
    };
    check_body(name, body)
}

/// The part after the leading `/` of an absolute name: something, no trailing `/`, good segments.
fn check_body(whole: &str, body: &str) -> Result<()> {
    if body.is_empty() || body.ends_with('/') {
        return Err(Error::name(
            whole,
            "must name something (no empty or trailing segment)",
        ));
    }
    check_segments(whole, body)
}

impl Names {
    /// The names of node `node` in `namespace` (a namespace without a leading `/` is taken as
    /// absolute), with the remap rules of the command line that concern it.
    ///
    /// # Errors
    /// [`ErrorKind::Name`](crate::ErrorKind::Name) naming the bad namespace, node name or remap.
    pub fn new(namespace: &str, node: &str, remaps: &[Remap]) -> Result<Names> {
        let body = namespace.trim_matches('/');
        if !body.is_empty() {
            check_segments(namespace, body)?;
        }
        if node.contains('/') {
            return Err(Error::name(
                node,
                "a node name has no '/' (use __ns for the namespace)",
            ));
        }
        check_segments(node, node)?;
        let names = Names {
            namespace: format!("/{body}"),
            node: node.to_owned(),
            remaps: remaps
                .iter()
                .filter(|r| r.node.as_deref().is_none_or(|n| n == node))
                .cloned()
                .collect(),
        };
        for r in &names.remaps {
            names.expand(&r.from)?;
            names.expand(&r.to)?;
        }
        Ok(names)
    }

    /// The namespace, absolute (`/` for the root).
    pub fn namespace(&self) -> &str {
        &self.namespace
    }

    /// The node's base name.
    pub fn node(&self) -> &str {
        &self.node
    }

    /// The node's fully qualified name, e.g. `/wrt/belief_estimator`.
    pub fn fully_qualified(&self) -> String {
        join(&self.namespace, &self.node)
    }

    /// `name` made absolute: `/x` stays, `x` goes under the namespace, `~` and `~/x` under the node.
    ///
    /// # Errors
    /// [`ErrorKind::Name`](crate::ErrorKind::Name) for an invalid name.
    pub fn expand(&self, name: &str) -> Result<String> {
        let full = if name == "~" {
            self.fully_qualified()
        } else if let Some(rest) = name.strip_prefix("~/") {
            join(&self.fully_qualified(), rest)
        } else if name.starts_with('/') {
            name.to_owned()
        } else {
            join(&self.namespace, name)
        };
        check_body(name, full.trim_start_matches('/'))?;
        Ok(full)
    }

    /// The absolute name the node uses for `name` after remapping: the first rule whose `from`
    /// expands to the same name wins.
    ///
    /// # Errors
    /// As [`Names::expand`].
    ///
    /// # Example
    /// ```
    /// use wrt_nodes::ros::{args::Remap, names::Names};
    /// let r = Remap { node: None, from: "belief".into(), to: "/b2".into() };
    /// let n = Names::new("/wrt", "est", &[r])?;
    /// assert_eq!(n.resolve("belief")?, "/b2");
    /// assert_eq!(n.resolve("/wrt/belief")?, "/b2");
    /// assert_eq!(n.resolve("other")?, "/wrt/other");
    /// # Ok::<(), wrt_nodes::Error>(())
    /// ```
    pub fn resolve(&self, name: &str) -> Result<String> {
        let full = self.expand(name)?;
        for r in &self.remaps {
            if self.expand(&r.from)? == full {
                return self.expand(&r.to);
            }
        }
        Ok(full)
    }
}

fn join(base: &str, rest: &str) -> String {
    if base == "/" {
        format!("/{rest}")
    } else {
        format!("{base}/{rest}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    fn remap(node: Option<&str>, from: &str, to: &str) -> Remap {
        Remap {
            node: node.map(Into::into),
            from: from.into(),
            to: to.into(),
        }
    }

    #[test]
    fn expansion() {
        let n = Names::new("wrt", "est", &[]).unwrap();
        assert_eq!(n.namespace(), "/wrt");
        assert_eq!(n.fully_qualified(), "/wrt/est");
        assert_eq!(n.expand("a/b").unwrap(), "/wrt/a/b");
        assert_eq!(n.expand("/a").unwrap(), "/a");
        assert_eq!(n.expand("~").unwrap(), "/wrt/est");
        assert_eq!(n.expand("~/p").unwrap(), "/wrt/est/p");
        let root = Names::new("/", "est", &[]).unwrap();
        assert_eq!(root.fully_qualified(), "/est");
        assert_eq!(root.expand("x").unwrap(), "/x");
    }

    #[test]
    fn remaps_apply_to_their_node_only() {
        let rules = [
            remap(Some("other"), "x", "/no"),
            remap(None, "~/p", "q"),
            remap(Some("est"), "/wrt/x", "/yes"),
        ];
        let n = Names::new("/wrt", "est", &rules).unwrap();
        assert_eq!(n.resolve("x").unwrap(), "/yes");
        assert_eq!(n.resolve("~/p").unwrap(), "/wrt/q");
        assert_eq!(n.resolve("p").unwrap(), "/wrt/p");
    }

    #[test]
    fn bad_names_are_named() {
        for (ns, node) in [
            ("/w rt", "est"),
            ("/wrt", "1est"),
            ("/wrt", ""),
            ("//a//b", "e"),
            ("/wrt", "a/b"),
        ] {
            let e = Names::new(ns, node, &[]).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Name, "{ns} {node}");
        }
        let n = Names::new("/", "e", &[]).unwrap();
        for bad in ["", "/", "a/", "a//b", "a-b", "~x"] {
            let e = n.expand(bad).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Name, "{bad}");
            assert!(e.to_string().contains(&format!("{bad:?}")), "{e}");
        }
        for bad in ["chatter", "/", "/a/", "/a//b", "/a b", "/1a"] {
            let e = check_absolute(bad).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Name, "{bad}");
            assert!(e.to_string().contains(&format!("{bad:?}")), "{e}");
        }
        let e = Names::new("/", "e", &[remap(None, "a", "b c")]).unwrap_err();
        assert!(e.to_string().contains("b c"), "{e}");
    }
}
