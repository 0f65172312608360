//! Words: tokenising, normalising, and the fixed word lists the interpreter knows (verbs,
//! prepositions, colours, sizes, synonyms, robot names).
//!
//! Everything is ASCII-case-insensitive. Any character that is not an ASCII letter or digit
//! separates words (so non-ASCII input degrades to separators, never to a panic); `, ; . ! ? :`
//! and line breaks also separate clauses. A possessive `'s` is dropped (`the G1's hand` reads
//! `the g1 hand`), and a `.` between two digits stays inside the number.

use orcestra_plan::{Embodiment, RobotModel};

/// Commands longer than this many characters are refused before tokenising: nobody speaks a
/// page, and it bounds the work on hostile input.
pub const MAX_COMMAND_CHARS: usize = 1000;

/// One token of a command.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Token {
    /// A lower-case ASCII word or number.
    Word(String),
    /// A clause break: `, ; . ! ? :` or a line break.
    Break,
}

/// Splits a command into lower-case words and clause breaks.
pub(crate) fn tokenise(text: &str) -> Vec<Token> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut word = String::new();
    let flush = |word: &mut String, tokens: &mut Vec<Token>| {
        if !word.is_empty() {
            tokens.push(Token::Word(std::mem::take(word)));
        }
    };
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c.is_ascii_alphanumeric() {
            word.push(c.to_ascii_lowercase());
        } else if c == '.'
            && word.chars().last().is_some_and(|l| l.is_ascii_digit())
            && next.is_some_and(|n| n.is_ascii_digit())
        {
            word.push('.');
        } else if matches!(c, '\'' | '\u{2019}' | '`') {
            // Possessive `'s` at the end of a word: drop it. Other apostrophes join
            // (`don't` → `dont`).
            let after = chars.get(i + 2).copied();
            if matches!(next, Some('s' | 'S')) && !after.is_some_and(|a| a.is_ascii_alphanumeric())
            {
                i += 1;
                flush(&mut word, &mut tokens);
            }
        } else if matches!(c, ',' | ';' | '.' | '!' | '?' | ':' | '\n' | '\r') {
            flush(&mut word, &mut tokens);
            if !matches!(tokens.last(), Some(Token::Break) | None) {
                tokens.push(Token::Break);
            }
        } else {
            flush(&mut word, &mut tokens);
        }
        i += 1;
    }
    flush(&mut word, &mut tokens);
    tokens
}

/// Splits a name (label, alias, robot or surface id) into words the way commands are split.
pub(crate) fn name_words(name: &str) -> Vec<String> {
    tokenise(name)
        .into_iter()
        .filter_map(|t| match t {
            Token::Word(w) => Some(w),
            Token::Break => None,
        })
        .collect()
}

/// Whether a word is a number (`3`, `0.5`): metric offsets in text are not understood.
pub(crate) fn is_number(word: &str) -> bool {
    word.chars().next().is_some_and(|c| c.is_ascii_digit())
        && word.chars().all(|c| c.is_ascii_digit() || c == '.')
}

/// Words that join clauses of a sequence: `then`, `and`, `afterwards`, `finally`, `next`
/// (not in `next to`), `after that`.
pub(crate) fn is_connective(words: &[String], i: usize) -> Option<usize> {
    let w = words.get(i)?.as_str();
    let next = words.get(i + 1).map(String::as_str);
    match w {
        "then" | "and" | "afterwards" | "afterward" | "finally" | "subsequently" | "later" => {
            Some(1)
        }
        "next" if next != Some("to") => Some(1),
        "after" if matches!(next, Some("that" | "this" | "it")) => Some(2),
        _ => None,
    }
}

/// Words that may stand before the verb without meaning anything (`please`, `can you`,
/// `I want you to`, `first`).
pub(crate) fn is_lead_filler(word: &str) -> bool {
    matches!(
        word,
        "please"
            | "now"
            | "first"
            | "also"
            | "then"
            | "can"
            | "could"
            | "would"
            | "will"
            | "you"
            | "i"
            | "want"
            | "we"
            | "need"
            | "lets"
            | "let"
            | "should"
            | "must"
            | "to"
            | "kindly"
            | "ok"
            | "okay"
            | "hey"
            | "so"
            | "the"
            | "a"
            | "an"
            | "just"
            | "like"
            | "d"
            | "id"
            | "and"
    )
}

/// Words an object phrase ignores: determiners, politeness, adverbs, generic place words.
pub(crate) fn is_stopword(word: &str) -> bool {
    matches!(
        word,
        "the"
            | "a"
            | "an"
            | "this"
            | "that"
            | "these"
            | "those"
            | "my"
            | "your"
            | "its"
            | "his"
            | "her"
            | "their"
            | "our"
            | "of"
            | "some"
            | "any"
            | "s"
            | "please"
            | "gently"
            | "slowly"
            | "quickly"
            | "carefully"
            | "now"
            | "just"
            | "again"
            | "up"
            | "down"
            | "all"
            | "way"
            | "me"
            | "us"
            | "very"
            | "also"
            | "exactly"
            | "directly"
            | "straight"
            | "right"
            | "left"
            | "top"
            | "position"
            | "location"
            | "spot"
            | "where"
            | "is"
            | "are"
            | "there"
            | "here"
            | "over"
            | "back"
            | "light"
            | "dark"
            | "bright"
            | "pale"
    )
}

/// Words that stand for "some object" without naming one (`the object`, `the orange one`).
pub(crate) fn is_wildcard(word: &str) -> bool {
    matches!(
        word,
        "object"
            | "objects"
            | "thing"
            | "things"
            | "item"
            | "items"
            | "one"
            | "stuff"
            | "something"
    )
}

/// Size classes of size words.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Size {
    /// `small`, `little`, `tiny`, `mini`.
    Small,
    /// `large`, `big`, `huge`, `giant`.
    Large,
}

/// The size class of a size word.
pub(crate) fn size_word(word: &str) -> Option<Size> {
    match word {
        "small" | "smaller" | "smallest" | "little" | "tiny" | "mini" => Some(Size::Small),
        "large" | "larger" | "largest" | "big" | "bigger" | "biggest" | "huge" | "giant" => {
            Some(Size::Large)
        }
        _ => None,
    }
}

/// Reference sRGB values of the colour words, for objects whose colour name is not one of
/// them (a scene may say `navy`); the nearest reference colour answers for the object.
pub(crate) const PALETTE: &[(&str, [f64; 3])] = &[
    ("red", [0.85, 0.1, 0.1]),
    ("orange", [1.0, 0.5, 0.0]),
    ("yellow", [0.95, 0.85, 0.1]),
    ("green", [0.1, 0.65, 0.2]),
    ("blue", [0.1, 0.35, 0.9]),
    ("purple", [0.5, 0.15, 0.65]),
    ("pink", [1.0, 0.55, 0.7]),
    ("brown", [0.55, 0.4, 0.22]),
    ("black", [0.05, 0.05, 0.05]),
    ("white", [0.95, 0.95, 0.93]),
    ("grey", [0.55, 0.56, 0.58]),
    ("cyan", [0.0, 0.8, 0.85]),
    ("magenta", [0.9, 0.0, 0.8]),
];

/// The canonical colour a colour word names (`gray` → `grey`, `silver` → `grey`).
pub(crate) fn colour_word(word: &str) -> Option<&'static str> {
    let canonical = match word {
        "gray" | "silver" | "metal" | "metallic" => "grey",
        "violet" | "lilac" | "lavender" => "purple",
        "gold" | "golden" => "yellow",
        "turquoise" | "teal" => "cyan",
        "navy" => "blue",
        "crimson" | "scarlet" => "red",
        "tan" => "brown",
        "cream" | "ivory" => "white",
        other => other,
    };
    PALETTE
        .iter()
        .map(|(name, _)| *name)
        .find(|name| *name == canonical)
}

/// The reference colour nearest an sRGB value (`None` for a non-finite value).
pub(crate) fn nearest_colour(rgb: [f32; 3]) -> Option<&'static str> {
    let mut best: Option<(&'static str, f64)> = None;
    for (name, reference) in PALETTE {
        let d: f64 = (0..3)
            .map(|k| (f64::from(rgb[k]) - reference[k]).powi(2))
            .sum();
        if !d.is_finite() {
            return None;
        }
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((name, d));
        }
    }
    best.map(|(n, _)| n)
}

/// Normalises a noun: plural to singular, then synonyms (`blocks` → `cube`).
pub(crate) fn normalise_noun(word: &str) -> String {
    let singular = singular(word);
    match singular.as_str() {
        "block" => "cube",
        "sphere" => "ball",
        "mug" => "cup",
        "flask" => "bottle",
        "carton" | "package" => "box",
        "pylon" => "cone",
        "barrel" => "drum",
        "spanner" => "wrench",
        _ => return singular,
    }
    .to_owned()
}

fn singular(word: &str) -> String {
    if word.len() > 3 {
        if let Some(stem) = word.strip_suffix("es")
            && ["x", "s", "z", "ch", "sh"]
                .iter()
                .any(|e| stem.ends_with(e))
        {
            return stem.to_owned();
        }
        if let Some(stem) = word.strip_suffix('s')
            && !(stem.ends_with('s') || stem.ends_with('u') || stem.ends_with('i'))
        {
            return stem.to_owned();
        }
    }
    word.to_owned()
}

/// Which robot a phrase names.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RobotWord {
    /// A catalogue model by one of its names (`kuka`, `ur`, `agilex`, `unitree`).
    Model(RobotModel),
    /// A kind of body, optionally the largest or smallest of them (`the big arm`).
    Kind(Embodiment, SizePref),
    /// Any robot (`the robot`).
    Any,
    /// A robot orcestra does not have (`drone`).
    Unsupported,
}

/// Preference among several robots of one kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SizePref {
    /// No preference: the nearest to the referenced objects.
    None,
    /// The one with the longest reach (`the big arm`).
    Largest,
    /// The one with the shortest reach (`the small arm`).
    Smallest,
}

/// Robot phrases, longest first within each word. `hand`/`left hand` are not here: they
/// are hand mentions.
pub(crate) const ROBOT_PHRASES: &[(&[&str], RobotWord)] = {
    use Embodiment::{Humanoid, Manipulator, MobileBase};
    use RobotWord::{Any, Kind, Model, Unsupported};
    &[
        (&["universal", "robots", "ur3"], Model(RobotModel::Ur3)),
        (&["universal", "robots"], Model(RobotModel::Ur3)),
        (&["universal", "robot"], Model(RobotModel::Ur3)),
        (&["ur", "3"], Model(RobotModel::Ur3)),
        (&["ur3"], Model(RobotModel::Ur3)),
        (&["ur"], Model(RobotModel::Ur3)),
        (&["kuka", "kr600"], Model(RobotModel::Kr600Fortec)),
        (&["kr", "600", "fortec"], Model(RobotModel::Kr600Fortec)),
        (&["kr600", "fortec"], Model(RobotModel::Kr600Fortec)),
        (&["kr", "600"], Model(RobotModel::Kr600Fortec)),
        (&["kr600"], Model(RobotModel::Kr600Fortec)),
        (&["kuka"], Model(RobotModel::Kr600Fortec)),
        (&["fortec"], Model(RobotModel::Kr600Fortec)),
        (&["agilex", "scout"], Model(RobotModel::ScoutV2)),
        (&["scout", "v2"], Model(RobotModel::ScoutV2)),
        (&["scout"], Model(RobotModel::ScoutV2)),
        (&["agilex"], Model(RobotModel::ScoutV2)),
        (&["unitree", "g1"], Model(RobotModel::G1)),
        (&["unitree"], Model(RobotModel::G1)),
        (&["g", "1"], Model(RobotModel::G1)),
        (&["g1"], Model(RobotModel::G1)),
        (&["big", "arm"], Kind(Manipulator, SizePref::Largest)),
        (&["large", "arm"], Kind(Manipulator, SizePref::Largest)),
        (&["heavy", "arm"], Kind(Manipulator, SizePref::Largest)),
        (&["huge", "arm"], Kind(Manipulator, SizePref::Largest)),
        (
            &["industrial", "robot"],
            Kind(Manipulator, SizePref::Largest),
        ),
        (&["industrial", "arm"], Kind(Manipulator, SizePref::Largest)),
        (&["big", "robot"], Kind(Manipulator, SizePref::Largest)),
        (&["large", "robot"], Kind(Manipulator, SizePref::Largest)),
        (&["big", "gripper"], Kind(Manipulator, SizePref::Largest)),
        (&["small", "arm"], Kind(Manipulator, SizePref::Smallest)),
        (&["little", "arm"], Kind(Manipulator, SizePref::Smallest)),
        (&["small", "robot"], Kind(Manipulator, SizePref::Smallest)),
        (&["little", "robot"], Kind(Manipulator, SizePref::Smallest)),
        (&["small", "gripper"], Kind(Manipulator, SizePref::Smallest)),
        (&["robot", "arm"], Kind(Manipulator, SizePref::None)),
        (&["robotic", "arm"], Kind(Manipulator, SizePref::None)),
        (&["end", "effector"], Kind(Manipulator, SizePref::None)),
        (
            &["tool", "center", "point"],
            Kind(Manipulator, SizePref::None),
        ),
        (
            &["tool", "centre", "point"],
            Kind(Manipulator, SizePref::None),
        ),
        (&["gripper"], Kind(Manipulator, SizePref::None)),
        (&["arm"], Kind(Manipulator, SizePref::None)),
        (&["manipulator"], Kind(Manipulator, SizePref::None)),
        (&["effector"], Kind(Manipulator, SizePref::None)),
        (&["tcp"], Kind(Manipulator, SizePref::None)),
        (&["cobot"], Kind(Manipulator, SizePref::None)),
        (&["mobile", "base"], Kind(MobileBase, SizePref::None)),
        (&["mobile", "robot"], Kind(MobileBase, SizePref::None)),
        (&["wheeled", "robot"], Kind(MobileBase, SizePref::None)),
        (&["base"], Kind(MobileBase, SizePref::None)),
        (&["rover"], Kind(MobileBase, SizePref::None)),
        (&["ugv"], Kind(MobileBase, SizePref::None)),
        (&["agv"], Kind(MobileBase, SizePref::None)),
        (&["cart"], Kind(MobileBase, SizePref::None)),
        (&["vehicle"], Kind(MobileBase, SizePref::None)),
        (&["platform"], Kind(MobileBase, SizePref::None)),
        (&["humanoid", "robot"], Kind(Humanoid, SizePref::None)),
        (&["humanoid"], Kind(Humanoid, SizePref::None)),
        (&["biped"], Kind(Humanoid, SizePref::None)),
        (&["android"], Kind(Humanoid, SizePref::None)),
        (&["robot"], Any),
        (&["bot"], Any),
        (&["machine"], Any),
        (&["twin"], Any),
        (&["drone"], Unsupported),
        (&["quadcopter"], Unsupported),
        (&["quadrotor"], Unsupported),
        (&["pr2"], Unsupported),
        (&["baxter"], Unsupported),
        (&["franka"], Unsupported),
        (&["fanuc"], Unsupported),
        (&["abb"], Unsupported),
        (&["turtlebot"], Unsupported),
        (&["roomba"], Unsupported),
        (&["atlas"], Unsupported),
        (&["helicopter"], Unsupported),
    ]
};

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        name_words(s)
    }

    #[test]
    fn tokenise_handles_possessives_numbers_and_breaks() {
        let t = tokenise("Raise the G1\u{2019}s left hand. Then 0.5, ok!");
        assert_eq!(
            t,
            vec![
                Token::Word("raise".into()),
                Token::Word("the".into()),
                Token::Word("g1".into()),
                Token::Word("left".into()),
                Token::Word("hand".into()),
                Token::Break,
                Token::Word("then".into()),
                Token::Word("0.5".into()),
                Token::Break,
                Token::Word("ok".into()),
                Token::Break,
            ]
        );
        assert_eq!(words("table_a"), vec!["table", "a"]);
        assert!(tokenise("\u{1F680}\u{0301}").is_empty());
    }

    #[test]
    fn nouns_and_colours_normalise() {
        assert_eq!(normalise_noun("boxes"), "box");
        assert_eq!(normalise_noun("blocks"), "cube");
        assert_eq!(normalise_noun("glass"), "glass");
        assert_eq!(colour_word("gray"), Some("grey"));
        assert_eq!(colour_word("cube"), None);
        assert_eq!(nearest_colour([0.3, 0.6, 0.95]), Some("blue"));
        assert_eq!(nearest_colour([f32::NAN, 0.0, 0.0]), None);
    }
}
