//! The fleet's side of authentication: NATS users with permissions limited to what
//! each party needs (`skillhost fleet credentials` writes them).
//!
//! - An **operator** may do anything: publish components, start and roll back
//!   rollouts, submit goals, read every host's events.
//! - A **host** may write only its own status, membership and events, read only its
//!   own desired versions and the rules, fetch components and catalog entries, read
//!   the live hosts' status (to tell a dead host's goal from a slow one), and take and
//!   end goals. It cannot publish a component, start a rollout, change another host's
//!   desired state or read another host's events.
//!
//! Permissions are on subjects, so they name JetStream's API subjects for the buckets
//! (see the crate docs for the layout).

use crate::connect::{
    CATALOG, COMPONENTS, DESIRED, GOAL_TAKERS, GOALS, GOALS_STREAM, HOSTS, MEMBERS, ROLLOUTS,
};

/// The subjects one user may publish to and subscribe to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Permissions {
    /// Subjects it may publish to (JetStream API requests included).
    pub publish: Vec<String>,
    /// Subjects it may subscribe to.
    pub subscribe: Vec<String>,
}

/// An operator: everything.
pub fn operator() -> Permissions {
    Permissions {
        publish: vec![">".into()],
        subscribe: vec![">".into()],
    }
}

/// Host `id`: its own subjects, reads of what it fetches, the goal queue.
pub fn host(id: &str) -> Permissions {
    let create =
        |stream: &str, filter: &str| format!("$JS.API.CONSUMER.CREATE.{stream}.*.{filter}");
    let direct = |stream: &str| format!("$JS.API.DIRECT.GET.{stream}.>");
    Permissions {
        publish: vec![
            // Opening the buckets and streams (never creating them).
            "$JS.API.STREAM.INFO.*".into(),
            // Its own status, membership and events.
            format!("$KV.{HOSTS}.{id}"),
            format!("$KV.{MEMBERS}.{id}"),
            crate::connect::events_subject(id),
            // Watching its own desired versions and the rules: named consumers, whose
            // API subject carries the filter (see the agent's watch).
            create(&format!("KV_{DESIRED}"), &format!("$KV.{DESIRED}.{id}.*")),
            create(&format!("KV_{DESIRED}"), &format!("$KV.{DESIRED}.rule.>")),
            format!("$JS.API.CONSUMER.MSG.NEXT.KV_{DESIRED}.*"),
            format!("$JS.API.CONSUMER.DELETE.KV_{DESIRED}.*"),
            // Components and their summaries (fleet-wide reads).
            direct(&format!("KV_{CATALOG}")),
            direct(&format!("OBJ_{COMPONENTS}")),
            // Chunks by sequence (the request's subject carries no object name).
            format!("$JS.API.DIRECT.GET.OBJ_{COMPONENTS}"),
            // The live hosts (a goal's host: dead or slow?): the members, and each
            // one's status from the stream's leader.
            format!("$JS.API.CONSUMER.CREATE.KV_{MEMBERS}"),
            direct(&format!("KV_{MEMBERS}")),
            format!("$JS.API.STREAM.MSG.GET.KV_{HOSTS}"),
            // Reading the rollouts and the goals (its console's Fleet view): listings
            // are consumers; reads, direct gets.
            format!("$JS.API.CONSUMER.CREATE.KV_{ROLLOUTS}"),
            direct(&format!("KV_{ROLLOUTS}")),
            format!("$JS.API.CONSUMER.CREATE.KV_{GOALS}"),
            // The goal queue and the goal records.
            format!("$JS.API.CONSUMER.INFO.{GOALS_STREAM}.{GOAL_TAKERS}"),
            format!("$JS.API.CONSUMER.MSG.NEXT.{GOALS_STREAM}.{GOAL_TAKERS}"),
            format!("$JS.ACK.{GOALS_STREAM}.{GOAL_TAKERS}.>"),
            direct(&format!("KV_{GOALS}")),
            format!("$KV.{GOALS}.>"),
            // Flow control of the push consumers that watches use.
            "$JS.FC.>".into(),
        ],
        subscribe: vec!["_INBOX.>".into()],
    }
}

/// A new random password: 32 hex digits from the operating system's CSPRNG.
pub fn password() -> String {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).expect("the operating system's random source");
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// One user of the server configuration.
#[derive(Debug, Clone)]
pub struct User {
    /// The NATS user name.
    pub name: String,
    /// Its password.
    pub password: String,
    /// What it may do.
    pub permissions: Permissions,
}

/// An `authorization { users = [...] }` block for nats-server's configuration.
pub fn server_config(users: &[User]) -> String {
    let list = |v: &[String]| {
        v.iter()
            .map(|s| format!("\"{s}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = String::from(
        "# skillhost fleet users (skillhost fleet credentials). Include it in the server's\n\
         # configuration: include ./auth.conf\nauthorization {\n  users = [\n",
    );
    for u in users {
        out.push_str(&format!(
            "    {{ user: \"{}\", password: \"{}\", permissions: {{ publish: {{ allow: [{}] }}, subscribe: {{ allow: [{}] }} }} }}\n",
            u.name,
            u.password,
            list(&u.permissions.publish),
            list(&u.permissions.subscribe)
        ));
    }
    out.push_str("  ]\n}\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_host_may_touch_only_its_own_keys_and_subjects() {
        let p = host("h1");
        assert!(p.publish.contains(&"$KV.skillhost_hosts.h1".to_string()));
        assert!(p.publish.contains(&"skillhost.events.h1".to_string()));
        for other in ["h2", ">", "*"] {
            assert!(!p.publish.contains(&format!("$KV.skillhost_hosts.{other}")));
            assert!(!p.publish.contains(&format!("skillhost.events.{other}")));
        }
        // No bucket, stream, object or rollout writes.
        assert!(!p.publish.iter().any(|s| s.contains("STREAM.CREATE")
            || s.starts_with("$KV.skillhost_rollouts")
            || s.starts_with("$KV.skillhost_catalog")
            || s.starts_with("$O.")));
        // The rollouts only read: listed (a consumer) and fetched (direct gets).
        let rollouts: Vec<&String> = p
            .publish
            .iter()
            .filter(|s| s.contains("skillhost_rollouts"))
            .collect();
        assert!(!rollouts.is_empty());
        assert!(
            rollouts
                .iter()
                .all(|s| s.starts_with("$JS.API.CONSUMER.CREATE.")
                    || s.starts_with("$JS.API.DIRECT.GET.")),
            "{rollouts:?}"
        );
        let conf = server_config(&[User {
            name: "host-h1".into(),
            password: "pw".into(),
            permissions: p,
        }]);
        assert!(
            conf.contains("user: \"host-h1\"") && conf.contains("\"_INBOX.>\""),
            "{conf}"
        );
    }
}
