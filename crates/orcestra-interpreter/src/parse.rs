//! Syntax: a command → clauses → verb, subject, head and prepositional phrases → mentions of
//! robots, hands, surfaces, pronouns and object phrases. Nothing here looks at geometry; the
//! scene only contributes its robot and surface ids and its multi-word object names.
//!
//! Grammar (informal):
//!
//! ```text
//! command  := clause ( SEP clause )*          SEP: , ; . ! ? : then, and, next, after that, ...
//! clause   := filler* subject? filler* VERB head? ( PREP phrase )*
//!           | head? ( PREP phrase )*          (elliptic: inherits the previous clause's verb)
//! subject  := robot mention                    ("the scout, drive to the box")
//! PREP     := to | towards | at | for | over | above | near | next to | in front of   (target)
//!           | on | onto | into | in | on top of                                      (destination)
//!           | from | off | out of                                                    (source)
//!           | with | using | by                                                      (instrument)
//! phrase   := ( robot | hand | surface | pronoun | object words )*
//! ```

use orcestra_plan::{Embodiment, Hand, RobotModel, Scene};

use crate::lexicon::{
    self, ROBOT_PHRASES, RobotWord, SizePref, Token, is_connective, is_lead_filler, is_stopword,
    name_words,
};
use crate::verbs::{Prep, VerbClass, prep_at, relation_at, verb_at};
use orcestra_plan::SpatialRelation;

/// A reference to a robot.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RobotRef {
    /// A placed robot by its id (index into `scene.robots`).
    Placed(usize),
    /// A catalogue model by name (`kuka`).
    Model(RobotModel),
    /// A kind of body (`the gripper`, `the big arm`, `the mobile base`).
    Kind(Embodiment, SizePref),
    /// Any robot (`the robot`).
    Any,
    /// A robot orcestra does not know (`the drone`).
    Unsupported,
}

/// A reference to a support surface.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum SurfaceRef {
    /// A surface by its id (index into `scene.surfaces`).
    Placed(usize),
    /// `the other table`.
    Other,
    /// `one table` (as in "from one table to the other").
    Unspecified,
    /// `the table`, `a bench`.
    Any,
    /// `the floor`.
    Floor,
    /// `table c` in a scene without it.
    Unknown,
}

/// Content words that name an object, as spoken.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Phrase {
    /// The words that carry meaning (no determiners, no adverbs).
    pub words: Vec<String>,
    /// The phrase as spoken, for messages (`bottle of milk`).
    pub text: String,
}

/// Something a phrase refers to.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Mention {
    /// A robot, with the words that named it.
    Robot { robot: RobotRef, text: String },
    /// A hand, with its side when said.
    Hand(Option<Hand>),
    /// A support surface, with the words that named it.
    Surface { surface: SurfaceRef, text: String },
    /// `it`, `them`.
    Pronoun(String),
    /// Words naming an object.
    Object(Phrase),
}

/// One clause of a command.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Clause {
    /// The clause's words, for messages.
    pub text: String,
    /// The verb (canonical form) and its class; `None` for an elliptic clause.
    pub verb: Option<(String, VerbClass)>,
    /// Robots named before the verb.
    pub subject: Vec<Mention>,
    /// Mentions between the verb and the first preposition (the direct object).
    pub head: Vec<Mention>,
    /// Prepositional phrases in order.
    pub args: Vec<(Prep, Vec<Mention>)>,
    /// Numbers that occurred in object phrases (not understood).
    pub numbers: Vec<String>,
    /// The clear gap of a relation, m (`10 cm from the box`, `5 cm left of the cup`).
    pub gap_m: Option<f64>,
}

/// Scene-derived vocabulary: robot ids, surface ids, multi-word object names.
pub(crate) struct Vocab {
    robots: Vec<(Vec<String>, usize)>,
    surfaces: Vec<(Vec<String>, usize)>,
    protected: Vec<Vec<String>>,
}

impl Vocab {
    /// Builds the vocabulary of a scene. Longer names come first so the longest match wins.
    pub(crate) fn new(scene: &Scene) -> Self {
        let mut robots: Vec<(Vec<String>, usize)> = scene
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| (name_words(&r.id), i))
            .filter(|(w, _)| !w.is_empty())
            .collect();
        robots.sort_by_key(|(w, _)| std::cmp::Reverse(w.len()));
        let mut surfaces: Vec<(Vec<String>, usize)> = scene
            .surfaces
            .iter()
            .enumerate()
            .map(|(i, s)| (name_words(&s.id), i))
            .filter(|(w, _)| !w.is_empty())
            .collect();
        surfaces.sort_by_key(|(w, _)| std::cmp::Reverse(w.len()));
        let mut protected: Vec<Vec<String>> = scene
            .objects
            .iter()
            .flat_map(|o| std::iter::once(&o.label).chain(o.aliases.iter()))
            .map(|n| name_words(n))
            .filter(|w| w.len() >= 2)
            .collect();
        protected.sort_by_key(|w| std::cmp::Reverse(w.len()));
        Vocab {
            robots,
            surfaces,
            protected,
        }
    }
}

fn starts_with(words: &[String], i: usize, pattern: &[String]) -> bool {
    words.len() >= i + pattern.len() && words[i..i + pattern.len()] == *pattern
}

fn starts_with_str(words: &[String], i: usize, pattern: &[&str]) -> bool {
    words.len() >= i + pattern.len()
        && words[i..i + pattern.len()]
            .iter()
            .zip(pattern)
            .all(|(w, p)| w == p)
}

/// Positions covered by a multi-word object name: they never read as a robot, hand or
/// preposition (`hand tool` is an object, not a hand).
fn protected_mask(words: &[String], vocab: &Vocab) -> Vec<bool> {
    let mut mask = vec![false; words.len()];
    for i in 0..words.len() {
        for name in &vocab.protected {
            if starts_with(words, i, name) {
                mask[i..i + name.len()].iter_mut().for_each(|m| *m = true);
            }
        }
    }
    mask
}

/// A robot mention at `words[i]` (placed id first, then catalogue and kind phrases).
fn robot_at(words: &[String], i: usize, vocab: &Vocab) -> Option<(Mention, usize)> {
    let text = |len: usize| words[i..i + len].join(" ");
    if let Some((w, idx)) = vocab.robots.iter().find(|(w, _)| starts_with(words, i, w)) {
        let len = w.len();
        return Some((
            Mention::Robot {
                robot: RobotRef::Placed(*idx),
                text: text(len),
            },
            len,
        ));
    }
    let (pattern, word) = ROBOT_PHRASES
        .iter()
        .filter(|(p, _)| starts_with_str(words, i, p))
        .max_by_key(|(p, _)| p.len())?;
    let robot = match word {
        RobotWord::Model(m) => RobotRef::Model(m.clone()),
        RobotWord::Kind(e, s) => RobotRef::Kind(*e, *s),
        RobotWord::Any => RobotRef::Any,
        RobotWord::Unsupported => RobotRef::Unsupported,
    };
    Some((
        Mention::Robot {
            robot,
            text: text(pattern.len()),
        },
        pattern.len(),
    ))
}

fn hand_at(words: &[String], i: usize) -> Option<(Mention, usize)> {
    let w = |k: usize| words.get(i + k).map(String::as_str);
    match (w(0)?, w(1)) {
        ("left", Some("hand" | "arm")) => Some((Mention::Hand(Some(Hand::Left)), 2)),
        ("right", Some("hand" | "arm")) => Some((Mention::Hand(Some(Hand::Right)), 2)),
        ("hand" | "hands", _) => Some((Mention::Hand(None), 1)),
        _ => None,
    }
}

fn surface_at(words: &[String], i: usize, vocab: &Vocab) -> Option<(Mention, usize)> {
    if let Some((w, idx)) = vocab
        .surfaces
        .iter()
        .find(|(w, _)| starts_with(words, i, w))
    {
        let len = w.len();
        return Some((
            Mention::Surface {
                surface: SurfaceRef::Placed(*idx),
                text: words[i..i + len].join(" "),
            },
            len,
        ));
    }
    let w = |k: usize| words.get(i + k).map(String::as_str);
    let (surface, len) = match (w(0)?, w(1)) {
        ("another" | "other" | "second", Some("table" | "tables" | "one")) => {
            (SurfaceRef::Other, 2)
        }
        ("other", _) => (SurfaceRef::Other, 1),
        ("one" | "first", Some("table")) => (SurfaceRef::Unspecified, 2),
        ("table", Some(x)) if x.len() == 1 || lexicon::is_number(x) => (SurfaceRef::Unknown, 2),
        ("table" | "tables" | "bench" | "desk" | "shelf" | "counter" | "workbench", _) => {
            (SurfaceRef::Any, 1)
        }
        ("floor" | "ground", _) => (SurfaceRef::Floor, 1),
        _ => return None,
    };
    Some((
        Mention::Surface {
            surface,
            text: words[i..i + len].join(" "),
        },
        len,
    ))
}

/// Reads the mentions of one phrase.
fn mentions(words: &[String], vocab: &Vocab, numbers: &mut Vec<String>) -> Vec<Mention> {
    let mask = protected_mask(words, vocab);
    let mut out = Vec::new();
    let mut run: Vec<String> = Vec::new();
    let flush = |run: &mut Vec<String>, out: &mut Vec<Mention>, numbers: &mut Vec<String>| {
        let content: Vec<String> = run.iter().filter(|w| !is_stopword(w)).cloned().collect();
        numbers.extend(content.iter().filter(|w| lexicon::is_number(w)).cloned());
        if !content.is_empty() {
            let start = run.iter().position(|w| !is_stopword(w)).unwrap_or(0);
            out.push(Mention::Object(Phrase {
                words: content,
                text: run[start..].join(" "),
            }));
        }
        run.clear();
    };
    let mut i = 0;
    while i < words.len() {
        let free = |len: usize| mask[i..(i + len).min(words.len())].iter().all(|m| !m);
        let found = surface_at(words, i, vocab)
            .or_else(|| hand_at(words, i))
            .or_else(|| robot_at(words, i, vocab))
            .or_else(|| {
                matches!(words[i].as_str(), "it" | "them")
                    .then(|| (Mention::Pronoun(words[i].clone()), 1))
            })
            .filter(|(_, len)| free(*len));
        match found {
            Some((m, len)) => {
                flush(&mut run, &mut out, numbers);
                out.push(m);
                i += len;
            }
            None => {
                run.push(words[i].clone());
                i += 1;
            }
        }
    }
    flush(&mut run, &mut out, numbers);
    out
}

/// Metres per unit word (`cm`, `millimetres`, `m`, ...).
fn unit_scale(word: &str) -> Option<f64> {
    match word {
        "mm" | "millimetre" | "millimetres" | "millimeter" | "millimeters" => Some(0.001),
        "cm" | "centimetre" | "centimetres" | "centimeter" | "centimeters" => Some(0.01),
        "m" | "metre" | "metres" | "meter" | "meters" => Some(1.0),
        _ => None,
    }
}

/// A number word: digits (`10`, `0.1`) or a small number spelled out (`five`).
fn number_value(word: &str) -> Option<f64> {
    const SPELLED: [&str; 11] = [
        "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
    ];
    if lexicon::is_number(word) {
        return word.parse::<f64>().ok().filter(|v| v.is_finite());
    }
    SPELLED.iter().position(|w| *w == word).map(|k| k as f64)
}

/// A distance at `words[i]`: `10 cm`, `0.1 m`, `100mm`, `five centimetres`, in metres, and
/// how many words it spans.
fn distance_at(words: &[String], i: usize) -> Option<(f64, usize)> {
    let word = words.get(i)?;
    if let Some(v) = number_value(word)
        && let Some(scale) = words.get(i + 1).and_then(|u| unit_scale(u))
    {
        return Some((v * scale, 2));
    }
    // "10cm" in one word.
    let split = word.find(|c: char| !(c.is_ascii_digit() || c == '.'))?;
    let (digits, unit) = word.split_at(split);
    let v = number_value(digits)?;
    unit_scale(unit).map(|scale| (v * scale, 1))
}

/// A relation with a distance at `words[i]`: `10 cm from`, `10 cm away from`, `5 cm left
/// of`; the relation, the gap in metres and the span.
fn gap_relation_at(words: &[String], i: usize) -> Option<(Prep, f64, usize)> {
    let (gap, len) = distance_at(words, i)?;
    let j = i + len;
    let w = |k: usize| words.get(j + k).map(String::as_str);
    let (prep, span) = match (w(0), w(1)) {
        (Some("from"), _) => (Prep::Rel(SpatialRelation::NextTo), 1),
        (Some("away"), Some("from")) => (Prep::Rel(SpatialRelation::NextTo), 2),
        _ => relation_at(words, j)?,
    };
    Some((prep, gap, len + span))
}

/// Splits `words` at prepositions (outside multi-word object names) into the head and
/// prepositional phrases; a distance before a relation (`10 cm from`) goes to `gap_m`.
fn segments(
    words: &[String],
    vocab: &Vocab,
    gap_m: &mut Option<f64>,
) -> (Vec<String>, Vec<(Prep, Vec<String>)>) {
    let mask = protected_mask(words, vocab);
    let mut head = Vec::new();
    let mut args: Vec<(Prep, Vec<String>)> = Vec::new();
    let mut i = 0;
    while i < words.len() {
        if !mask[i]
            && let Some((prep, gap, len)) = gap_relation_at(words, i)
        {
            gap_m.get_or_insert(gap);
            args.push((prep, Vec::new()));
            i += len;
            continue;
        }
        if !mask[i]
            && let Some((prep, len)) = prep_at(words, i)
        {
            args.push((prep, Vec::new()));
            i += len;
            continue;
        }
        match args.last_mut() {
            Some((_, seg)) => seg.push(words[i].clone()),
            None => head.push(words[i].clone()),
        }
        i += 1;
    }
    (head, args)
}

fn parse_clause(words: &[String], vocab: &Vocab) -> Clause {
    let mut numbers = Vec::new();
    let mut subject = Vec::new();
    let mut verb = None;
    let mut i = 0;
    while i < words.len() {
        if let Some((v, class, span)) = verb_at(words, i) {
            verb = Some((v, class, i + span));
            break;
        }
        if let Some((m, len)) = robot_at(words, i, vocab) {
            subject.push(m);
            i += len;
            continue;
        }
        if is_lead_filler(&words[i]) {
            i += 1;
            continue;
        }
        break;
    }
    let (verb, rest) = match verb {
        Some((v, class, end)) => (Some((v, class)), &words[end..]),
        None => {
            subject.clear();
            (None, words)
        }
    };
    let mut gap_m = None;
    let (head, args) = segments(rest, vocab, &mut gap_m);
    let head = mentions(&head, vocab, &mut numbers);
    let args = args
        .into_iter()
        .map(|(p, seg)| (p, mentions(&seg, vocab, &mut numbers)))
        .collect();
    Clause {
        text: words.join(" "),
        verb,
        subject,
        head,
        args,
        numbers,
        gap_m,
    }
}

/// Parses a command into clauses. A clause that only names a robot (`scout, drive to the
/// box`) becomes the subject of the next clause.
pub(crate) fn parse_command(command: &str, vocab: &Vocab) -> Vec<Clause> {
    let mut chunks: Vec<Vec<String>> = vec![Vec::new()];
    for token in lexicon::tokenise(command) {
        match token {
            Token::Break => chunks.push(Vec::new()),
            Token::Word(w) => {
                if let Some(last) = chunks.last_mut() {
                    last.push(w);
                }
            }
        }
    }
    let mut clause_words: Vec<Vec<String>> = Vec::new();
    for chunk in chunks {
        let mut current = Vec::new();
        let mut i = 0;
        while i < chunk.len() {
            if let Some(len) = is_connective(&chunk, i) {
                clause_words.push(std::mem::take(&mut current));
                i += len;
            } else {
                current.push(chunk[i].clone());
                i += 1;
            }
        }
        clause_words.push(current);
    }
    let mut clauses: Vec<Clause> = clause_words
        .iter()
        .filter(|w| w.iter().any(|w| !is_lead_filler(w)))
        .map(|w| parse_clause(w, vocab))
        .collect();
    let mut k = 0;
    while k + 1 < clauses.len() {
        let c = &clauses[k];
        let only_robots = c.verb.is_none()
            && c.args.is_empty()
            && !c.head.is_empty()
            && c.head.iter().all(|m| matches!(m, Mention::Robot { .. }));
        if only_robots && clauses[k + 1].verb.is_some() {
            let vocative = clauses.remove(k);
            clauses[k].subject.splice(0..0, vocative.head);
        } else {
            k += 1;
        }
    }
    clauses
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        let mut s = Scene::empty("t", [5.0, 5.0]);
        s.surfaces.push(orcestra_plan::SupportSurface {
            id: "table_a".into(),
            centre: [0.0, 0.0],
            height: 0.75,
            half_extents: [0.4, 0.3],
            yaw: 0.0,
            thickness: 0.04,
        });
        s
    }

    #[test]
    fn clauses_split_on_then_and_punctuation() {
        let v = Vocab::new(&scene());
        let c = parse_command(
            "Move the gripper to the orange cube. Then to the black box!",
            &v,
        );
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].verb.as_ref().map(|v| v.0.as_str()), Some("move"));
        assert!(c[1].verb.is_none());
        assert_eq!(c[1].args.len(), 1);
    }

    #[test]
    fn possessive_robot_and_hand_read_as_mentions() {
        let v = Vocab::new(&scene());
        let c = parse_command("raise the G1's left hand to the bottle", &v);
        assert_eq!(c.len(), 1);
        assert!(matches!(
            c[0].head[0],
            Mention::Robot {
                robot: RobotRef::Model(RobotModel::G1),
                ..
            }
        ));
        assert_eq!(c[0].head[1], Mention::Hand(Some(Hand::Left)));
    }

    #[test]
    fn surface_ids_win_over_determiners() {
        let v = Vocab::new(&scene());
        let c = parse_command("move the cube from table a to the other", &v);
        let (p, m) = &c[0].args[0];
        assert_eq!(*p, Prep::From);
        assert!(matches!(
            m[0],
            Mention::Surface {
                surface: SurfaceRef::Placed(0),
                ..
            }
        ));
        assert!(matches!(
            c[0].args[1].1[0],
            Mention::Surface {
                surface: SurfaceRef::Other,
                ..
            }
        ));
    }

    #[test]
    fn vocative_robot_becomes_subject() {
        let v = Vocab::new(&scene());
        let c = parse_command("scout, drive to the box", &v);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].subject.len(), 1);
    }

    #[test]
    fn distances_before_relations_are_read_in_metres() {
        let v = Vocab::new(&scene());
        for (text, gap, rel) in [
            (
                "place the cube 10 cm from the box",
                0.1,
                SpatialRelation::NextTo,
            ),
            (
                "place the cube 0.1 m from the box",
                0.1,
                SpatialRelation::NextTo,
            ),
            (
                "place the cube 100 mm away from the box",
                0.1,
                SpatialRelation::NextTo,
            ),
            (
                "place the cube 100mm from the box",
                0.1,
                SpatialRelation::NextTo,
            ),
            (
                "place the cube 5 centimetres left of the box",
                0.05,
                SpatialRelation::LeftOf,
            ),
            (
                "place the cube five cm behind the box",
                0.05,
                SpatialRelation::Behind,
            ),
        ] {
            let c = parse_command(text, &v);
            let got = c[0].gap_m.unwrap_or(f64::NAN);
            assert!((got - gap).abs() < 1e-12, "{text}: {got}");
            assert_eq!(c[0].args[0].0, Prep::Rel(rel), "{text}");
            assert!(c[0].numbers.is_empty(), "{text}");
        }
        let c = parse_command("move the cube 5 cm up", &v);
        assert_eq!(c[0].gap_m, None);
        assert_eq!(c[0].numbers, ["5"]);
    }
}
