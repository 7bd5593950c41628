//! Mapping of the engine's [`ConfigError`]s (whose keys are the engine's
//! names, in SI) back to the scenario key they concern, with the user's
//! text beside the SI value.

use toml_edit::{Item, Table};

use tether_core::ConfigError;

use super::errors::{At, Problem};
use super::read::raw_text;
use super::spans::{segs, Seg};
use super::tables::{config_problem, split_index, CsvTable};

/// What reading a document learnt besides the configuration: needed to
/// map later engine errors back to the document.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Info {
    /// Engine key → scenario key (`lead.mass` → `lead.weight`, …).
    pub aliases: Vec<(String, String)>,
    /// Scenario key → unit symbol in the scenario's units.
    pub labels: Vec<(String, &'static str)>,
    /// Tables read from CSV files.
    pub csv: Vec<CsvTable>,
    /// Keys that were given but have no effect.
    pub warnings: Vec<String>,
}

/// The scenario key an engine key refers to.
pub(crate) fn scenario_key(engine_key: &str, info: &Info) -> String {
    let (base, index) = split_index(engine_key);
    let with_index = |k: &str| match index {
        Some(i) => format!("{k}[{i}]"),
        None => k.to_string(),
    };
    match base {
        "release.position" if index == Some(2) => return "release.altitude".to_string(),
        "follower.initial_velocity" => return with_index("follower.velocity"),
        "atmosphere.density" => return "environment.density".to_string(),
        "atmosphere.speed_of_sound" => return "environment.speed_of_sound".to_string(),
        _ => {}
    }
    match info.aliases.iter().rev().find(|(e, _)| e == base) {
        Some((_, s)) => with_index(s),
        None => engine_key.to_string(),
    }
}

/// The item at a key path of a document.
fn item_at<'a>(doc: &'a Table, key: &str) -> Option<&'a Item> {
    let mut item: Option<&Item> = None;
    for seg in segs(key) {
        item = match (item, seg) {
            (None, Seg::Key(k)) => doc.get(&k),
            (Some(i), Seg::Key(k)) => i.get(k.as_str()),
            (Some(i), Seg::Index(n)) => i.get(n),
            (None, Seg::Index(_)) => None,
        };
        item?;
    }
    item
}

/// Maps an engine [`ConfigError`] to a problem at the scenario key it
/// concerns, with the user's text beside the SI value.
pub(crate) fn engine_problem(e: &ConfigError, doc: &Table, info: &Info) -> Problem {
    let key = scenario_key(&e.key, info);
    let (base, index) = split_index(&key);
    let unit = info
        .labels
        .iter()
        .rev()
        .find(|(k, _)| k == base)
        .map_or("", |(_, u)| *u);
    for csv in &info.csv {
        if let Some(column) = base.strip_prefix(&format!("{}.", csv.key)) {
            let (at, user) = csv.at(column, index);
            return config_problem(e, &key, user.as_deref(), unit, at);
        }
    }
    let user = item_at(doc, &key).and_then(Item::as_value).map(raw_text);
    config_problem(e, &key, user.as_deref(), unit, At::Value(key.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn engine_keys_map_to_scenario_keys() {
        let mut info = Info::default();
        info.aliases
            .push(("lead.mass".to_string(), "lead.weight".to_string()));
        assert_eq!(scenario_key("lead.mass", &info), "lead.weight");
        assert_eq!(
            scenario_key("release.position[2]", &info),
            "release.altitude"
        );
        assert_eq!(
            scenario_key("release.position[1]", &info),
            "release.position[1]"
        );
        assert_eq!(
            scenario_key("follower.initial_velocity[0]", &info),
            "follower.velocity[0]"
        );
        assert_eq!(
            scenario_key("atmosphere.density", &info),
            "environment.density"
        );
        assert_eq!(scenario_key("tether.beads", &info), "tether.beads");
    }
}
