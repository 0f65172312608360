//! Verbs and prepositions: which command family a verb asks for (in any inflection, with
//! its particle: `pick up`, `knock over`), and how a preposition relates its phrase to the
//! verb.

use orcestra_plan::SpatialRelation;

/// What a verb asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum VerbClass {
    /// Move a robot somewhere; the robot's body decides the plan kind.
    Move {
        /// Whether a bare object after the verb is the destination (`approach the cube`)
        /// rather than the thing to carry (`move the cube to table b`).
        head_is_target: bool,
    },
    /// Drive a mobile base.
    Drive,
    /// Raise a humanoid's hand (or lift an object with an arm).
    Raise,
    /// Put an object somewhere.
    Place,
    /// Pick an object up.
    Pick,
    /// Touch or push something: asks for contact.
    Contact,
    /// Something no robot here can do.
    Impossible,
}

/// `move X`: X is the thing moved (a robot, or an object to carry).
const MOVE: VerbClass = VerbClass::Move {
    head_is_target: false,
};
/// `approach X`: X is where to go.
const TARGET: VerbClass = VerbClass::Move {
    head_is_target: true,
};

/// The verbs the interpreter knows: `(word, class)`.
const VERBS: &[(&str, VerbClass)] = &[
    ("move", MOVE),
    ("go", TARGET),
    ("goto", TARGET),
    ("bring", MOVE),
    ("take", MOVE),
    ("send", MOVE),
    ("shift", MOVE),
    ("position", MOVE),
    ("guide", MOVE),
    ("approach", TARGET),
    ("reach", TARGET),
    ("visit", TARGET),
    ("hover", TARGET),
    ("point", TARGET),
    ("head", TARGET),
    ("travel", TARGET),
    ("run", TARGET),
    ("come", TARGET),
    ("drive", VerbClass::Drive),
    ("navigate", VerbClass::Drive),
    ("roll", VerbClass::Drive),
    ("steer", VerbClass::Drive),
    ("ride", VerbClass::Drive),
    ("park", VerbClass::Drive),
    ("raise", VerbClass::Raise),
    ("lift", VerbClass::Raise),
    ("extend", VerbClass::Raise),
    ("stretch", VerbClass::Raise),
    ("put", VerbClass::Place),
    ("place", VerbClass::Place),
    ("set", VerbClass::Place),
    ("carry", VerbClass::Place),
    ("transfer", VerbClass::Place),
    ("relocate", VerbClass::Place),
    ("transport", VerbClass::Place),
    ("deliver", VerbClass::Place),
    ("stack", VerbClass::Place),
    ("drop", VerbClass::Place),
    ("lay", VerbClass::Place),
    ("pick", VerbClass::Pick),
    ("grab", VerbClass::Pick),
    ("grasp", VerbClass::Pick),
    ("grip", VerbClass::Pick),
    ("fetch", VerbClass::Pick),
    ("get", VerbClass::Pick),
    ("collect", VerbClass::Pick),
    ("seize", VerbClass::Pick),
    ("push", VerbClass::Contact),
    ("hit", VerbClass::Contact),
    ("touch", VerbClass::Contact),
    ("knock", VerbClass::Contact),
    ("poke", VerbClass::Contact),
    ("tap", VerbClass::Contact),
    ("press", VerbClass::Contact),
    ("bump", VerbClass::Contact),
    ("strike", VerbClass::Contact),
    ("nudge", VerbClass::Contact),
    ("shove", VerbClass::Contact),
    ("kick", VerbClass::Contact),
    ("punch", VerbClass::Contact),
    ("slap", VerbClass::Contact),
    ("prod", VerbClass::Contact),
    ("tip", VerbClass::Contact),
];

/// Verbs recognised as verbs but beyond every robot orcestra drives.
const IMPOSSIBLE_VERBS: &[&str] = &[
    "fly", "jump", "swim", "dance", "walk", "climb", "throw", "toss", "sing", "speak", "talk",
    "cook", "eat", "drink", "open", "close", "pour", "cut", "paint", "weld", "screw", "unscrew",
    "sleep", "sit", "stand", "kneel", "wave", "clap", "shake", "spin", "rotate", "turn", "flip",
    "crawl", "hop", "shoot", "launch", "explode", "destroy", "break", "smash", "crush", "fold",
    "wash", "clean", "sweep", "draw", "write", "type", "juggle", "bake", "build", "assemble",
    "play", "sort", "count", "say", "tell", "show", "look", "see", "find", "watch", "stop", "wait",
    "follow", "hug", "kiss", "laugh", "cry", "dig", "float", "teleport",
];

/// Verbs the error message offers as examples.
pub(crate) const KNOWN_VERBS_HINT: &str =
    "move, go, drive, raise, reach, put, place, carry, pick up, push, touch";

/// Candidate stems of an inflected verb form (`moves`, `moving`, `moved`, `dropped`).
fn verb_forms(word: &str) -> Vec<String> {
    let mut forms = vec![word.to_owned()];
    let mut push = |s: &str| {
        if !s.is_empty() && !forms.iter().any(|f| f == s) {
            forms.push(s.to_owned());
        }
    };
    for suffix in ["ing", "ed"] {
        if let Some(stem) = word.strip_suffix(suffix) {
            push(stem);
            push(&format!("{stem}e"));
            let b = stem.as_bytes();
            if b.len() >= 2 && b[b.len() - 1] == b[b.len() - 2] {
                push(&stem[..stem.len() - 1]);
            }
        }
    }
    if let Some(stem) = word.strip_suffix("es") {
        push(stem);
    }
    if let Some(stem) = word.strip_suffix('s') {
        push(stem);
    }
    if let Some(stem) = word.strip_suffix('d') {
        push(stem);
    }
    forms
}

/// The verb at `words[i]`: its canonical form, class and how many words it spans
/// (`pick up`, `knock over`, `put down` span two).
pub(crate) fn verb_at(words: &[String], i: usize) -> Option<(String, VerbClass, usize)> {
    let word = words.get(i)?;
    for form in verb_forms(word) {
        let class = VERBS
            .iter()
            .find(|(v, _)| *v == form)
            .map(|(_, c)| *c)
            .or_else(|| {
                IMPOSSIBLE_VERBS
                    .contains(&form.as_str())
                    .then_some(VerbClass::Impossible)
            });
        if let Some(class) = class {
            let particle = words.get(i + 1).map(String::as_str);
            let span = match (form.as_str(), particle) {
                ("pick" | "put" | "set" | "lay", Some("up" | "down")) => 2,
                ("knock" | "tip" | "push", Some("over")) => 2,
                _ => 1,
            };
            return Some((form, class, span));
        }
    }
    None
}

/// How a preposition relates its phrase to the verb.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Prep {
    /// `to`, `towards`, `at`, `for`, `over`, `above`, `near`: a target.
    To,
    /// `on`, `onto`, `into`, `in`, `on top of`: a destination to put something on.
    On,
    /// `from`, `off`: where an object comes from.
    From,
    /// `with`, `using`: the robot or hand to use.
    With,
    /// `by`: the robot to use (`by the ur3`), or beside an object (`by the cup`).
    By,
    /// A spatial relation: `left of`, `to the right of`, `in front of`, `behind`, `next to`,
    /// `beside`, `N cm from`. For motion it is a target like [`Prep::To`].
    Rel(SpatialRelation),
}

/// The preposition at `words[i]` and how many words it spans.
pub(crate) fn prep_at(words: &[String], i: usize) -> Option<(Prep, usize)> {
    if let Some(found) = relation_at(words, i) {
        return Some(found);
    }
    let w = |k: usize| words.get(i + k).map(String::as_str);
    match (w(0)?, w(1), w(2)) {
        ("on", Some("top"), Some("of")) => Some((Prep::On, 3)),
        ("close" | "up" | "over" | "right" | "closer", Some("to"), _) => Some((Prep::To, 2)),
        ("out", Some("of"), _) => Some((Prep::From, 2)),
        ("to" | "towards" | "toward" | "at" | "for" | "above" | "near", _, _) => {
            Some((Prep::To, 1))
        }
        ("over", _, _) => Some((Prep::To, 1)),
        ("on" | "onto" | "upon" | "into" | "in", _, _) => Some((Prep::On, 1)),
        ("from" | "off", _, _) => Some((Prep::From, 1)),
        ("with" | "using", _, _) => Some((Prep::With, 1)),
        ("by", _, _) => Some((Prep::By, 1)),
        _ => None,
    }
}

/// A spatial-relation preposition at `words[i]`: `(to|on) the left of`, `left of`, `to the
/// right of`, `right of`, `in front of`, `behind`, `next to`, `beside`, `(away) from` after
/// a distance is read by the parser.
pub(crate) fn relation_at(words: &[String], i: usize) -> Option<(Prep, usize)> {
    let w = |k: usize| words.get(i + k).map(String::as_str);
    let side = |word: Option<&str>| match word {
        Some("left") => Some(SpatialRelation::LeftOf),
        Some("right") => Some(SpatialRelation::RightOf),
        _ => None,
    };
    // "to the left of", "on the right of", "to the left side of"
    if matches!(w(0), Some("to" | "on" | "at"))
        && w(1) == Some("the")
        && let Some(r) = side(w(2))
    {
        if w(3) == Some("of") {
            return Some((Prep::Rel(r), 4));
        }
        if w(3) == Some("side") && w(4) == Some("of") {
            return Some((Prep::Rel(r), 5));
        }
    }
    if let Some(r) = side(w(0))
        && w(1) == Some("of")
    {
        return Some((Prep::Rel(r), 2));
    }
    match (w(0)?, w(1), w(2)) {
        ("in", Some("front"), Some("of")) => Some((Prep::Rel(SpatialRelation::InFrontOf), 3)),
        ("behind", _, _) => Some((Prep::Rel(SpatialRelation::Behind), 1)),
        ("in", Some("back"), Some("of")) => Some((Prep::Rel(SpatialRelation::Behind), 3)),
        ("next", Some("to"), _) => Some((Prep::Rel(SpatialRelation::NextTo), 2)),
        ("beside" | "besides" | "alongside", _, _) => Some((Prep::Rel(SpatialRelation::NextTo), 1)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lexicon::name_words;

    fn words(s: &str) -> Vec<String> {
        name_words(s)
    }

    #[test]
    fn verbs_are_found_in_inflected_forms() {
        for (w, v) in [("moving", "move"), ("drives", "drive"), ("dropped", "drop")] {
            assert_eq!(
                verb_at(&words(w), 0).map(|v| v.0),
                Some(v.to_owned()),
                "{w}"
            );
        }
        assert_eq!(verb_at(&words("pick up"), 0).map(|v| v.2), Some(2));
        assert_eq!(verb_at(&words("box"), 0), None);
        assert_eq!(
            verb_at(&words("fly"), 0).map(|v| v.1),
            Some(VerbClass::Impossible)
        );
    }

    #[test]
    fn relation_prepositions_span_their_words() {
        for (text, rel, span) in [
            ("to the left of", SpatialRelation::LeftOf, 4),
            ("left of", SpatialRelation::LeftOf, 2),
            ("on the right of", SpatialRelation::RightOf, 4),
            ("in front of", SpatialRelation::InFrontOf, 3),
            ("behind", SpatialRelation::Behind, 1),
            ("next to", SpatialRelation::NextTo, 2),
            ("beside", SpatialRelation::NextTo, 1),
        ] {
            assert_eq!(
                prep_at(&words(text), 0),
                Some((Prep::Rel(rel), span)),
                "{text}"
            );
        }
        assert_eq!(prep_at(&words("to the cube"), 0), Some((Prep::To, 1)));
        assert_eq!(prep_at(&words("by the cup"), 0), Some((Prep::By, 1)));
    }
}
