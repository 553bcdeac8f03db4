use serde::Serialize;
use std::collections::BTreeMap;

/// What an import wrote, and what it had to work around.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ImportReport {
    /// Messages written per topic.
    pub messages: BTreeMap<String, u64>,
    /// Things the importer changed or assumed, for the user to know (e.g. synthesized stamps).
    pub warnings: Vec<String>,
}

impl ImportReport {
    /// Counts one message on `topic`.
    pub fn count(&mut self, topic: &str) {
        *self.messages.entry(topic.to_string()).or_default() += 1;
    }

    /// Number of messages written on `topic`.
    pub fn on(&self, topic: &str) -> u64 {
        self.messages.get(topic).copied().unwrap_or(0)
    }
}
