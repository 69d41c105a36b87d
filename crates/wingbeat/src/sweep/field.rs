//! Scenario fields named by dotted paths with indices
//! (`flight.velocity_m_s[0]`, `bird.feathers[*].length_m`), looked up and
//! set in the scenario as a TOML value tree.

use std::fmt;

use toml::Value;

/// One step of a path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Step {
    /// A table's key.
    Key(String),
    /// An array's element.
    Index(usize),
    /// Every element of an array (`[*]`).
    All,
}

/// A parsed field path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldPath {
    text: String,
    steps: Vec<Step>,
}

/// One number a path names: where it is, and its value in the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Leaf {
    /// The concrete steps (no `[*]`).
    steps: Vec<Step>,
    /// Whether the base holds an integer there (a count such as
    /// `wingbeat.frames`), which only whole values may replace.
    pub integer: bool,
    /// The base's value.
    pub base: f64,
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl FieldPath {
    /// Parses `a.b[0].c`, `a[*].b`, `a[1][0]`.
    pub fn parse(text: &str) -> Result<FieldPath, String> {
        let mut steps = Vec::new();
        for part in text.split('.') {
            let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!(
                    "`{text}` is not a field path: each part is a name of letters, digits and `_`, optionally followed by indices such as `[0]` or `[*]` (e.g. `flight.velocity_m_s[0]`)"
                ));
            }
            steps.push(Step::Key(key.to_string()));
            while !rest.is_empty() {
                let (index, after) = rest
                    .split_once(']')
                    .ok_or_else(|| format!("`{text}`: an index is not closed by `]`"))?;
                steps.push(match index {
                    "*" => Step::All,
                    i => Step::Index(i.parse().map_err(|_| {
                        format!("`{text}`: `[{i}]` is not an index (a whole number from 0, or `*` for every element)")
                    })?),
                });
                rest = match after.strip_prefix('[') {
                    Some(r) => r,
                    None if after.is_empty() => "",
                    None => {
                        return Err(format!(
                            "`{text}`: `{after}` after an index; separate names with `.`"
                        ))
                    }
                };
            }
        }
        Ok(FieldPath {
            text: text.to_string(),
            steps,
        })
    }

    /// Whether the path has a `[*]`.
    #[must_use]
    pub fn has_wildcard(&self) -> bool {
        self.steps.contains(&Step::All)
    }

    /// The numbers the path names in `root`, in order; an error says which
    /// step does not exist (with the fields nearest to it) or that the
    /// field is not a number.
    pub fn leaves(&self, root: &Value) -> Result<Vec<Leaf>, String> {
        let mut out = Vec::new();
        self.walk(root, 0, &mut Vec::new(), &mut out, root)?;
        Ok(out)
    }

    fn walk(
        &self,
        v: &Value,
        at: usize,
        done: &mut Vec<Step>,
        out: &mut Vec<Leaf>,
        root: &Value,
    ) -> Result<(), String> {
        let Some(step) = self.steps.get(at) else {
            let (base, integer) = match v {
                Value::Float(x) => (*x, false),
                Value::Integer(i) => (*i as f64, true),
                other => {
                    return Err(format!(
                        "`{}` is {}, not a number: a sweep varies numbers",
                        shown(done),
                        kind(other)
                    ))
                }
            };
            out.push(Leaf {
                steps: done.clone(),
                integer,
                base,
            });
            return Ok(());
        };
        match (step, v) {
            (Step::Key(k), Value::Table(t)) => match t.get(k) {
                Some(next) => {
                    done.push(step.clone());
                    self.walk(next, at + 1, done, out, root)?;
                    done.pop();
                    Ok(())
                }
                None => Err(self.unknown(root)),
            },
            (Step::Index(i), Value::Array(a)) => match a.get(*i) {
                Some(next) => {
                    done.push(step.clone());
                    self.walk(next, at + 1, done, out, root)?;
                    done.pop();
                    Ok(())
                }
                None => Err(format!(
                    "`{}`: index {i} is out of range; `{}` has {} elements (from 0)",
                    self.text,
                    shown(done),
                    a.len()
                )),
            },
            (Step::All, Value::Array(a)) => {
                if a.is_empty() {
                    return Err(format!("`{}`: `{}` is empty", self.text, shown(done)));
                }
                for (i, next) in a.iter().enumerate() {
                    done.push(Step::Index(i));
                    self.walk(next, at + 1, done, out, root)?;
                    done.pop();
                }
                Ok(())
            }
            (Step::Key(_), other) => Err(format!(
                "`{}`: `{}` is {}, which has no named fields",
                self.text,
                shown(done),
                kind(other)
            )),
            (_, other) => Err(format!(
                "`{}`: `{}` is {}, not a list to index",
                self.text,
                shown(done),
                kind(other)
            )),
        }
    }

    /// The error for a path that names no field: the nearest numeric
    /// fields of the base, by edit distance with indices written `[*]`.
    fn unknown(&self, root: &Value) -> String {
        let mut all = Vec::new();
        numeric_paths(root, &mut String::new(), &mut all);
        all.sort();
        all.dedup();
        let wanted = generic(&self.text);
        let mut near: Vec<(usize, &String)> = all
            .iter()
            .map(|p| (strsim::levenshtein(&wanted, p), p))
            .filter(|(d, p)| *d <= (p.len() / 3).max(2))
            .collect();
        near.sort();
        let near: Vec<String> = near.iter().take(4).map(|(_, p)| format!("`{p}`")).collect();
        if near.is_empty() {
            format!(
                "`{}` is not a field of the base scenario (the scenario reference in the guide lists them)",
                self.text
            )
        } else {
            format!(
                "`{}` is not a field of the base scenario; did you mean {}?",
                self.text,
                near.join(" or ")
            )
        }
    }
}

/// Sets every leaf to `value` (or scales it by `value` when `scale`).
pub fn set(root: &mut Value, leaves: &[Leaf], value: f64, scale: bool) {
    for leaf in leaves {
        let mut v = &mut *root;
        for s in &leaf.steps {
            v = match (s, v) {
                (Step::Key(k), Value::Table(t)) => t.get_mut(k).expect("a resolved leaf"),
                (Step::Index(i), Value::Array(a)) => &mut a[*i],
                _ => unreachable!("leaves are resolved against this tree's shape"),
            };
        }
        let x = if scale { leaf.base * value } else { value };
        *v = if leaf.integer {
            // The spec's checks made `x` a whole number in range.
            Value::Integer(x as i64)
        } else {
            Value::Float(x)
        };
    }
}

fn shown(steps: &[Step]) -> String {
    let mut s = String::new();
    for st in steps {
        match st {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
            Step::All => s.push_str("[*]"),
        }
    }
    s
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "text",
        Value::Integer(_) | Value::Float(_) => "a number",
        Value::Boolean(_) => "true or false",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "a list",
        Value::Table(_) => "a section",
    }
}

/// `a[3].b[0]` as `a[*].b[*]`.
fn generic(path: &str) -> String {
    let mut out = String::new();
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push_str("[*]");
            }
            ']' => in_index = false,
            _ if in_index => {}
            c => out.push(c),
        }
    }
    out
}

/// Every numeric field's path below `v`, indices as `[*]`.
fn numeric_paths(v: &Value, prefix: &mut String, out: &mut Vec<String>) {
    match v {
        Value::Integer(_) | Value::Float(_) => out.push(prefix.clone()),
        Value::Table(t) => {
            for (k, next) in t {
                let len = prefix.len();
                if !prefix.is_empty() {
                    prefix.push('.');
                }
                prefix.push_str(k);
                numeric_paths(next, prefix, out);
                prefix.truncate(len);
            }
        }
        Value::Array(a) => {
            let len = prefix.len();
            prefix.push_str("[*]");
            for next in a {
                numeric_paths(next, prefix, out);
            }
            prefix.truncate(len);
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree() -> Value {
        toml::from_str(
            "[flight]\nvelocity_m_s = [4.36, 0.0, 0.0]\ng_m_s2 = 9.81\n[bird]\nmass_kg = 0.043\nname = \"x\"\nfrequency = 12\n[[bird.feathers]]\nlength_m = 0.1\n[[bird.feathers]]\nlength_m = 0.2\n",
        )
        .unwrap()
    }

    #[test]
    fn paths_name_numbers_and_are_set() {
        let mut t = tree();
        let p = FieldPath::parse("flight.velocity_m_s[0]").unwrap();
        let l = p.leaves(&t).unwrap();
        assert_eq!(l.len(), 1);
        assert_eq!(l[0].base, 4.36);
        set(&mut t, &l, 6.0, false);
        assert_eq!(t["flight"]["velocity_m_s"][0].as_float(), Some(6.0));
        let all = FieldPath::parse("bird.feathers[*].length_m").unwrap();
        assert!(all.has_wildcard());
        let l = all.leaves(&t).unwrap();
        assert_eq!(l.iter().map(|x| x.base).collect::<Vec<_>>(), [0.1, 0.2]);
        set(&mut t, &l, 2.0, true);
        assert_eq!(t["bird"]["feathers"][1]["length_m"].as_float(), Some(0.4));
        let n = FieldPath::parse("bird.frequency")
            .unwrap()
            .leaves(&t)
            .unwrap();
        assert!(n[0].integer);
    }

    #[test]
    fn wrong_paths_say_what_is_wrong() {
        let t = tree();
        let e = |p: &str| FieldPath::parse(p).and_then(|p| p.leaves(&t)).unwrap_err();
        assert!(
            e("bird.mas_kg").contains("did you mean `bird.mass_kg`"),
            "{}",
            e("bird.mas_kg")
        );
        assert!(e("flight.velocity_m_s[3]").contains("index 3 is out of range"));
        assert!(e("bird.name").contains("is text, not a number"));
        assert!(e("bird.mass_kg.x").contains("no named fields"));
        assert!(e("flight[0]").contains("not a list"));
        assert!(e("flight.velocity_m_s[x]").contains("not an index"));
        assert!(e("flight..g").contains("not a field path"));
        assert!(e("flight.velocity_m_s[0").contains("not closed"));
        assert!(e("flight.velocity_m_s[0]x").contains("after an index"));
        assert!(e("nothing.like.it").contains("is not a field of the base scenario"));
    }
}
