//! Node and topic names as rcl resolves them: validation, expansion and `-r` remapping.
//!
//! How it fits: [`args`](super::args) parses each `-r` argument into a [`RemapRule`] with
//! [`remap_rule`] and keeps them in a [`Remapping`], which gives the node's name, namespace
//! and every resolved topic name; [`settings`](super::settings) checks each topic parameter
//! with [`validate_topic_name`].
//!
//! Name resolution follows rcl: `~` is the node's fully qualified name, `{node}` and
//! `{ns}`/`{namespace}` are substituted, a relative name is put under the namespace, an absolute
//! name is kept; remap rules compare fully qualified names (the rule's `from` is resolved the
//! same way) and the first matching rule wins, its `to` resolved the same way. A `node:` prefix
//! limits a rule to the node of that (original) name.

/// What a remap rule changes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RemapKind {
    /// A topic (or service) name: `from:=to`.
    Topic {
        /// Name to match (resolved before comparing).
        from: String,
        /// Replacement (resolved).
        to: String,
    },
    /// `__ns:=/ns`.
    Namespace(String),
    /// `__node:=name`.
    NodeName(String),
}

/// One `-r` rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemapRule {
    /// The `node:` prefix, if the rule is limited to one node.
    pub node: Option<String>,
    /// What it does.
    pub kind: RemapKind,
}

/// The remap rules of a node whose name in code is `default_node_name`, in command-line order.
#[derive(Debug, Clone)]
pub struct Remapping {
    default_node_name: String,
    rules: Vec<RemapRule>,
}

impl Remapping {
    /// No rules yet, for the node named `default_node_name` in code.
    pub fn new(default_node_name: &str) -> Remapping {
        Remapping {
            default_node_name: default_node_name.to_string(),
            rules: Vec::new(),
        }
    }

    /// Adds a rule after the others (an earlier rule wins).
    pub fn push(&mut self, rule: RemapRule) {
        self.rules.push(rule);
    }

    /// The rules, in command-line order.
    pub fn rules(&self) -> &[RemapRule] {
        &self.rules
    }

    /// The node name: the first `__node` rule that applies, else the name given to `new`.
    pub fn node_name(&self) -> &str {
        self.rules
            .iter()
            .filter(|r| self.rule_applies_to(r, &self.default_node_name))
            .find_map(|r| match &r.kind {
                RemapKind::NodeName(n) => Some(n.as_str()),
                _ => None,
            })
            .unwrap_or(&self.default_node_name)
    }

    /// The node namespace: the first `__ns` rule that applies, else `default_ns` (made absolute).
    pub fn namespace(&self, default_ns: &str) -> String {
        self.rules
            .iter()
            .filter(|r| self.rule_applies_to(r, &self.default_node_name))
            .find_map(|r| match &r.kind {
                RemapKind::Namespace(ns) => Some(ns.clone()),
                _ => None,
            })
            .unwrap_or_else(|| normalize_namespace(default_ns))
    }

    /// The fully qualified node name, e.g. `/ride/metro_ride_node`.
    pub fn fully_qualified_name(&self, default_ns: &str) -> String {
        join_name(&self.namespace(default_ns), self.node_name())
    }

    /// Resolves `name` for this node and applies the remap rules.
    ///
    /// `node_ns` is the namespace the node was created with in code; an `__ns` rule overrides it
    /// (so passing the already-resolved [`Remapping::namespace`] gives the same result). Relative
    /// names go under the namespace (`speed` in `/x` → `/x/speed`), `~/foo` under the node's
    /// fully qualified name (`/x/node/foo`), absolute names stay; then the first `-r` rule whose
    /// resolved `from` equals the resolved name replaces it by its resolved `to`.
    pub fn remap_topic(&self, name: &str, node_ns: &str) -> String {
        let ns = self.namespace(node_ns);
        let node = self.node_name();
        let resolved = expand_name(name, node, &ns);
        for rule in &self.rules {
            if !self.rule_applies_to(rule, node) {
                continue;
            }
            if let RemapKind::Topic { from, to } = &rule.kind {
                if expand_name(from, node, &ns) == resolved {
                    return expand_name(to, node, &ns);
                }
            }
        }
        resolved
    }

    fn rule_applies_to(&self, rule: &RemapRule, node_name: &str) -> bool {
        rule.node.as_deref().is_none_or(|n| n == node_name)
    }
}

/// Expands a topic name as rcl does: `~` → `ns/node`, `{node}`, `{ns}`/`{namespace}`
/// substituted, relative names put under `ns`, absolute names unchanged.
pub fn expand_name(name: &str, node: &str, ns: &str) -> String {
    let ns = normalize_namespace(ns);
    let fqn = join_name(&ns, node);
    let mut s = if name == "~" {
        fqn.clone()
    } else if let Some(rest) = name.strip_prefix("~/") {
        join_name(&fqn, rest)
    } else {
        name.to_string()
    };
    s = s
        .replace("{node}", node)
        .replace("{namespace}", &ns)
        .replace("{ns}", &ns);
    // `{ns}` of the root namespace is `/`, so `{ns}/x` would give `//x`.
    while s.contains("//") {
        s = s.replace("//", "/");
    }
    if s.starts_with('/') {
        s
    } else {
        join_name(&ns, &s)
    }
}

fn join_name(ns: &str, rest: &str) -> String {
    let ns = ns.trim_end_matches('/');
    let rest = rest.trim_start_matches('/');
    format!("{ns}/{rest}")
}

fn normalize_namespace(ns: &str) -> String {
    let trimmed = ns.trim_end_matches('/');
    if trimmed.is_empty() {
        "/".to_string()
    } else if trimmed.starts_with('/') {
        trimmed.to_string()
    } else {
        format!("/{trimmed}")
    }
}

fn is_token(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Checks a topic name (relative, absolute, `~` or with substitutions) the way rcl validates
/// remap rules; `Err` says why.
pub fn validate_topic_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        return Err("the name is empty".into());
    }
    if name.len() > crate::limits::MAX_NAME_BYTES {
        return Err(format!(
            "the name is {} bytes long; at most {} bytes",
            name.len(),
            crate::limits::MAX_NAME_BYTES
        ));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || "_/~{}".contains(*c)))
    {
        return Err(format!("`{c}` is not allowed in a topic name"));
    }
    if name.len() > 1 && name.ends_with('/') {
        return Err("the name ends with `/`".into());
    }
    if name == "/" {
        return Err("`/` alone is not a topic name".into());
    }
    if name.contains("//") {
        return Err("the name contains `//`".into());
    }
    if let Some(pos) = name.find('~') {
        if pos != 0 || (name.len() > 1 && !name.starts_with("~/")) || name[1..].contains('~') {
            return Err("`~` may only start the name, as `~` or `~/...`".into());
        }
    }
    let mut depth = 0;
    for c in name.chars() {
        match c {
            '{' if depth == 0 => depth = 1,
            '}' if depth == 1 => depth = 0,
            '{' | '}' => return Err("unbalanced `{}` substitution".into()),
            _ => {}
        }
    }
    if depth != 0 {
        return Err("unbalanced `{}` substitution".into());
    }
    for token in name.split('/').filter(|t| !t.is_empty() && *t != "~") {
        if token.starts_with(|c: char| c.is_ascii_digit()) {
            return Err(format!("the token `{token}` starts with a digit"));
        }
    }
    Ok(())
}

/// The rule `[node:]from:=to` of a `-r` argument, checked as rcl checks it: `__ns` takes an
/// absolute namespace, `__node` (or `__name`) a node name, anything else two topic names
/// ([`validate_topic_name`]). `Err` says why the rule is refused.
pub fn remap_rule(node: Option<&str>, from: &str, to: &str) -> Result<RemapRule, String> {
    if let Some(n) = node {
        if !is_token(n) {
            return Err("the node prefix must be a node name ([A-Za-z0-9_]+)".to_string());
        }
    }
    if from.is_empty() || to.is_empty() {
        return Err("both sides of := must be non-empty".to_string());
    }
    if to.contains(':') {
        return Err("`:` is not allowed in the replacement".to_string());
    }
    let kind = match from {
        "__ns" => {
            if !to.starts_with('/') {
                return Err("the namespace must be absolute (start with `/`)".to_string());
            }
            if to != "/" {
                validate_topic_name(to).map_err(|r| format!("invalid namespace: {r}"))?;
                if to.contains(['~', '{']) {
                    return Err("the namespace may not use `~` or substitutions".to_string());
                }
            }
            RemapKind::Namespace(to.to_string())
        }
        "__node" | "__name" => {
            if !is_token(to) {
                return Err("a node name may only hold [A-Za-z0-9_]".to_string());
            }
            if to.starts_with(|c: char| c.is_ascii_digit()) {
                return Err("a node name may not start with a digit".to_string());
            }
            if to.len() > crate::limits::MAX_NAME_BYTES {
                return Err(format!(
                    "the node name is {} bytes long; at most {} bytes",
                    to.len(),
                    crate::limits::MAX_NAME_BYTES
                ));
            }
            RemapKind::NodeName(to.to_string())
        }
        _ => {
            validate_topic_name(from).map_err(|r| format!("invalid name to match: {r}"))?;
            validate_topic_name(to).map_err(|r| format!("invalid replacement: {r}"))?;
            RemapKind::Topic {
                from: from.to_string(),
                to: to.to_string(),
            }
        }
    };
    Ok(RemapRule {
        node: node.map(str::to_string),
        kind,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn name_resolution() {
        let a = Remapping::new("ride_node");
        assert_eq!(a.remap_topic("speed", "/x"), "/x/speed");
        assert_eq!(a.remap_topic("speed", "/"), "/speed");
        assert_eq!(a.remap_topic("speed", ""), "/speed");
        assert_eq!(a.remap_topic("train/speed", "/x/y"), "/x/y/train/speed");
        assert_eq!(a.remap_topic("/abs/speed", "/x"), "/abs/speed");
        assert_eq!(a.remap_topic("~/foo", "/ns"), "/ns/ride_node/foo");
        assert_eq!(a.remap_topic("~", "/ns"), "/ns/ride_node");
        assert_eq!(a.remap_topic("~/foo", "/"), "/ride_node/foo");
        assert_eq!(a.remap_topic("{node}/state", "/ns"), "/ns/ride_node/state");
        assert_eq!(a.remap_topic("{ns}/x", "/ns"), "/ns/x");
        assert_eq!(a.remap_topic("{namespace}/x", "/"), "/x");
    }

    #[test]
    fn validate_names() {
        for good in ["a", "/a/b", "~", "~/a", "{node}/x", "a_1/b"] {
            assert!(validate_topic_name(good).is_ok(), "{good}");
        }
        for bad in [
            "", "/", "a//b", "a/", "a~", "~a", "1a", "a/1b", "a{b", "a}b", "a.b", "{{a}}",
        ] {
            assert!(validate_topic_name(bad).is_err(), "{bad}");
        }
    }
}
