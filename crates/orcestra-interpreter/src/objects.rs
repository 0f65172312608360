//! Matching noun phrases to scene objects, and the confidence κ of a match.
//!
//! The rules are documented on the crate (`# Scoring` in `lib.rs`); the constants are
//! public there.

use std::collections::BTreeSet;

use orcestra_plan::{LabelledObject, Scene};

use crate::lexicon::{
    Size, colour_word, is_stopword, is_wildcard, name_words, nearest_colour, normalise_noun,
    size_word,
};
use crate::parse::Phrase;

/// Score of a phrase that equals an object's label.
pub const LABEL_SCORE: f64 = 0.95;
/// Score of a phrase that equals one of an object's aliases.
pub const ALIAS_SCORE: f64 = 0.85;
/// Score of a phrase without nouns (`the object`) for every object.
pub const WILDCARD_SCORE: f64 = 0.9;
/// Penalty per term of a name that the phrase does not say.
pub const MISSING_TERM_PENALTY: f64 = 0.15;
/// Penalty per noun of the phrase that the name does not have.
pub const EXTRA_NOUN_PENALTY: f64 = 0.3;
/// Penalty per fitting colour or size word the name does not contain.
pub const ATTRIBUTE_PENALTY: f64 = 0.05;
/// Penalty for a size word that neither fits nor contradicts the object.
pub const SIZE_NEUTRAL_PENALTY: f64 = 0.2;
/// Factor on the score when a colour or size contradicts the object.
pub const CONFLICT_FACTOR: f64 = 0.3;
/// Objects scoring below this do not match.
pub const MATCH_THRESHOLD: f64 = 0.4;
/// Objects within this of the best text score are rivals.
pub const RIVAL_WINDOW: f64 = 0.1;
/// Weight of the context prior in the ranking.
pub const CONTEXT_WEIGHT: f64 = 0.2;
/// Ranking margin by which the context must separate rivals to count as resolving them.
pub const CONTEXT_MARGIN: f64 = 0.05;
/// κ factor for an ambiguity the context resolved.
pub const RESOLVED_FACTOR: f64 = 0.8;
/// κ factor for an unresolved ambiguity.
pub const AMBIGUOUS_FACTOR: f64 = 0.5;

#[derive(Debug, Clone, Default, PartialEq)]
struct Terms {
    colours: BTreeSet<&'static str>,
    sizes: BTreeSet<Size>,
    nouns: BTreeSet<String>,
}

fn terms(words: &[String]) -> Terms {
    let mut t = Terms::default();
    for w in words {
        if is_stopword(w) || is_wildcard(w) {
            continue;
        }
        if let Some(c) = colour_word(w) {
            t.colours.insert(c);
        } else if let Some(s) = size_word(w) {
            t.sizes.insert(s);
        } else {
            t.nouns.insert(normalise_noun(w));
        }
    }
    t
}

/// How well a size word fits an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fit {
    Fits,
    Neutral,
    Contradicts,
}

/// How an object matched.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum MatchKind {
    /// The phrase is the label.
    Label,
    /// The phrase is this alias.
    Alias(String),
    /// Part of this name.
    Partial(String),
    /// No nouns: any object (`the object`).
    Wildcard,
}

fn colour_fits(obj: &LabelledObject, colour: &str) -> bool {
    colour_word(&obj.colour.name.to_ascii_lowercase()) == Some(colour)
        || obj.colour.name.eq_ignore_ascii_case(colour)
        || nearest_colour(obj.colour.rgb) == Some(colour)
}

/// Largest bounding-box side, m.
pub(crate) fn extent(obj: &LabelledObject) -> f64 {
    let h = obj.shape.half_extents();
    2.0 * h[0].max(h[1]).max(h[2])
}

/// Applies the attribute rules (colours and sizes the name does not contain).
fn attributes(
    mut s: f64,
    phrase: &Terms,
    name: &Terms,
    obj: &LabelledObject,
    fit: &dyn Fn(Size) -> Fit,
) -> f64 {
    let mut conflict = false;
    for c in phrase.colours.difference(&name.colours) {
        if colour_fits(obj, c) {
            s -= ATTRIBUTE_PENALTY;
        } else {
            conflict = true;
        }
    }
    for z in phrase.sizes.difference(&name.sizes) {
        match fit(*z) {
            Fit::Fits => s -= ATTRIBUTE_PENALTY,
            Fit::Neutral => s -= SIZE_NEUTRAL_PENALTY,
            Fit::Contradicts => conflict = true,
        }
    }
    if conflict {
        s *= CONFLICT_FACTOR;
    }
    s.clamp(0.0, 1.0)
}

fn object_score(
    phrase: &Terms,
    obj: &LabelledObject,
    fit: &dyn Fn(Size) -> Fit,
) -> (f64, MatchKind) {
    if phrase.nouns.is_empty() {
        let s = attributes(WILDCARD_SCORE, phrase, &Terms::default(), obj, fit);
        return (s, MatchKind::Wildcard);
    }
    let names = std::iter::once((obj.label.as_str(), LABEL_SCORE, true))
        .chain(obj.aliases.iter().map(|a| (a.as_str(), ALIAS_SCORE, false)));
    let mut best = (0.0, MatchKind::Partial(obj.label.clone()));
    for (name, base, is_label) in names {
        let n = terms(&name_words(name));
        let (s, kind) = if *phrase == n {
            let kind = if is_label {
                MatchKind::Label
            } else {
                MatchKind::Alias(name.to_owned())
            };
            (base, kind)
        } else if phrase.nouns.intersection(&n.nouns).next().is_none() {
            (0.0, MatchKind::Partial(name.to_owned()))
        } else {
            let missing = n.nouns.difference(&phrase.nouns).count()
                + n.colours.difference(&phrase.colours).count()
                + n.sizes.difference(&phrase.sizes).count();
            let extra = phrase.nouns.difference(&n.nouns).count();
            let s =
                base - MISSING_TERM_PENALTY * missing as f64 - EXTRA_NOUN_PENALTY * extra as f64;
            let kind = if missing == 0 && extra == 0 {
                if is_label {
                    MatchKind::Label
                } else {
                    MatchKind::Alias(name.to_owned())
                }
            } else {
                MatchKind::Partial(name.to_owned())
            };
            (attributes(s, phrase, &n, obj, fit), kind)
        };
        if s > best.0 + 1e-12 {
            best = (s, kind);
        }
    }
    best
}

/// Whether a phrase names no noun (`the object`, `the orange one`): it matches any object.
pub(crate) fn is_generic(phrase: &Phrase) -> bool {
    terms(&phrase.words).nouns.is_empty()
}

/// Which objects a phrase may pick from, and how to describe the restriction in messages.
#[derive(Debug, Clone)]
pub(crate) struct Scope {
    /// One flag per scene object.
    pub allowed: Vec<bool>,
    /// `on table_b`, when restricted.
    pub description: Option<String>,
}

impl Scope {
    /// Every object.
    pub(crate) fn all(scene: &Scene) -> Self {
        Scope {
            allowed: vec![true; scene.objects.len()],
            description: None,
        }
    }
}

/// Text scores of every object for a phrase (0 outside the scope).
pub(crate) fn text_scores(scene: &Scene, phrase: &Phrase, scope: &Scope) -> Vec<(f64, MatchKind)> {
    let t = terms(&phrase.words);
    let allowed = |i: usize| scope.allowed.get(i).copied().unwrap_or(false);
    let no_size = Terms {
        sizes: BTreeSet::new(),
        ..t.clone()
    };
    let neutral = |_: Size| Fit::Neutral;
    // Objects the phrase matches when size words are ignored: the field sizes compare in.
    let field: Vec<usize> = (0..scene.objects.len())
        .filter(|&i| allowed(i) && object_score(&no_size, &scene.objects[i], &neutral).0 > 0.0)
        .collect();
    let extents: Vec<f64> = field.iter().map(|&i| extent(&scene.objects[i])).collect();
    let (min, max) = extents
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &e| {
            (a.min(e), b.max(e))
        });
    scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, obj)| {
            if !allowed(i) {
                return (0.0, MatchKind::Partial(obj.label.clone()));
            }
            let e = extent(obj);
            let fit = |z: Size| {
                let (is_min, is_max) = (e <= min + 1e-9, e >= max - 1e-9);
                match (z, field.len() >= 2) {
                    (Size::Small, true) if is_min => Fit::Fits,
                    (Size::Small, true) if is_max => Fit::Contradicts,
                    (Size::Large, true) if is_max => Fit::Fits,
                    (Size::Large, true) if is_min => Fit::Contradicts,
                    (_, true) => Fit::Neutral,
                    (Size::Small, false) if e <= 0.2 => Fit::Fits,
                    (Size::Small, false) if e >= 0.5 => Fit::Contradicts,
                    (Size::Large, false) if e >= 0.3 => Fit::Fits,
                    (Size::Large, false) if e <= 0.1 => Fit::Contradicts,
                    _ => Fit::Neutral,
                }
            };
            object_score(&t, obj, &fit)
        })
        .collect()
}

/// A phrase resolved to one object.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Resolved {
    /// Index into `scene.objects`.
    pub object: usize,
    /// `κ` in [0, 1].
    pub kappa: f64,
    /// Text score `q`.
    pub score: f64,
    /// How it matched.
    pub kind: MatchKind,
    /// Other objects within [`RIVAL_WINDOW`] of its text score, best first.
    pub rivals: Vec<usize>,
    /// Whether the context prior decided between rivals.
    pub context_resolved: bool,
}

fn no_match_reason(scene: &Scene, phrase: &Phrase, scope: &Scope) -> String {
    let labels: Vec<&str> = scene
        .objects
        .iter()
        .enumerate()
        .filter(|(i, _)| scope.allowed.get(*i).copied().unwrap_or(false))
        .map(|(_, o)| o.label.as_str())
        .collect();
    match (&scope.description, scene.objects.is_empty()) {
        (_, true) => format!(
            "no object matches '{}'; the scene has no labelled objects",
            phrase.text
        ),
        (Some(d), false) => format!(
            "no object {d} matches '{}'; {d}: {}",
            phrase.text,
            if labels.is_empty() {
                "nothing".to_owned()
            } else {
                labels.join(", ")
            }
        ),
        (None, false) => format!(
            "no object matches '{}'; known objects: {}",
            phrase.text,
            scene
                .objects
                .iter()
                .map(|o| o.label.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The objects a phrase could mean before context: every match within [`RIVAL_WINDOW`] of
/// the best. Used to infer the robot before resolving with its context.
pub(crate) fn candidates(
    scene: &Scene,
    phrase: &Phrase,
    scope: &Scope,
) -> Result<Vec<usize>, String> {
    let scores = text_scores(scene, phrase, scope);
    let best = scores.iter().map(|s| s.0).fold(0.0, f64::max);
    if best < MATCH_THRESHOLD {
        return Err(no_match_reason(scene, phrase, scope));
    }
    Ok((0..scores.len())
        .filter(|&i| scores[i].0 >= best - RIVAL_WINDOW - 1e-12)
        .collect())
}

/// Resolves a phrase to one object with a context prior `prior[i] ∈ [0, 1]`.
pub(crate) fn resolve(
    scene: &Scene,
    phrase: &Phrase,
    scope: &Scope,
    prior: &[f64],
) -> Result<Resolved, String> {
    let scores = text_scores(scene, phrase, scope);
    let p = |i: usize| {
        prior
            .get(i)
            .copied()
            .filter(|v| v.is_finite())
            .unwrap_or(0.0)
            .clamp(0.0, 1.0)
    };
    let mut ranked: Vec<(usize, f64)> = (0..scores.len())
        .filter(|&i| scores[i].0 >= MATCH_THRESHOLD)
        .map(|i| (i, scores[i].0 + CONTEXT_WEIGHT * p(i)))
        .collect();
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let Some(&(object, rank)) = ranked.first() else {
        return Err(no_match_reason(scene, phrase, scope));
    };
    let (score, kind) = scores[object].clone();
    let rivals: Vec<usize> = ranked
        .iter()
        .skip(1)
        .filter(|(i, _)| scores[*i].0 >= score - RIVAL_WINDOW - 1e-12)
        .map(|(i, _)| *i)
        .collect();
    let (kappa, context_resolved) = match rivals.first() {
        None => (score, false),
        Some(&r) => {
            let rival_rank = scores[r].0 + CONTEXT_WEIGHT * p(r);
            if rank - rival_rank >= CONTEXT_MARGIN - 1e-12 {
                (score * RESOLVED_FACTOR, true)
            } else {
                (score * AMBIGUOUS_FACTOR, false)
            }
        }
    };
    Ok(Resolved {
        object,
        kappa: kappa.clamp(0.0, 1.0),
        score,
        kind,
        rivals,
        context_resolved,
    })
}
