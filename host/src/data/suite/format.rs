//! The suite file (text, version 1; the layout is in the module docs of `data::suite`).

use super::{ReplayAgent, STEPS, Scenario, Suite};
use crate::data::{AgentLabel, text};
use anyhow::{Result, bail, ensure};
use std::fmt::Write as _;
use std::path::Path;

impl Suite {
    /// The suite file's text (see the module docs).
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let clean = |s: &str| s.split_whitespace().collect::<Vec<_>>().join("_");
        let _ = writeln!(o, "flowmppi-suite 1");
        let _ = writeln!(o, "name {}", clean(&self.name));
        let _ = writeln!(o, "rule {}", self.rule.replace(['\n', '\r'], " "));
        let _ = writeln!(o, "selection {}", self.selection.replace(['\n', '\r'], " "));
        let _ = writeln!(o, "candidates {}", self.candidates);
        let _ = writeln!(o, "scenarios {}", self.scenarios.len());
        for s in &self.scenarios {
            let _ = writeln!(
                o,
                "scenario {} {} {} {:.4} {:.4} {:.6} {:.4} {:.4} {}",
                clean(&s.source),
                s.robot_id,
                s.k0,
                s.start[0],
                s.start[1],
                s.heading,
                s.goal[0],
                s.goal[1],
                s.agents.len()
            );
            o.push_str("path");
            for p in &s.robot_path {
                let _ = write!(o, " {:.4} {:.4}", p[0], p[1]);
            }
            o.push('\n');
            for a in &s.agents {
                let _ = write!(o, "agent {} {}", a.id, a.label);
                for p in &a.pos {
                    match p {
                        Some(p) => {
                            let _ = write!(o, " {:.4} {:.4}", p[0], p[1]);
                        }
                        None => o.push_str(" - -"),
                    }
                }
                o.push('\n');
            }
        }
        o
    }

    /// Writes the suite file to `path` (via a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::output::write_atomic(path, self.to_text().as_bytes())
    }
}

/// Reads a suite file written by [`Suite::write`].
pub fn read_suite(path: &Path) -> Result<Suite> {
    let s = text::read(path)?;
    parse_suite(path, &s)
}

/// [`read_suite`] on text already read; `path` names the file in errors.
pub fn parse_suite(path: &Path, s: &str) -> Result<Suite> {
    let d = path.display();
    let mut it = text::lines(s);
    let mut next = |what: &str| -> Result<(usize, &str)> {
        it.next().ok_or_else(|| anyhow::anyhow!("{d}: file ends before {what}"))
    };
    let (ln, l) = next("the header")?;
    ensure!(l.trim() == "flowmppi-suite 1", "{d}:{ln}: not a flowmppi suite file (version 1): {l:?}");
    let field = |(ln, l): (usize, &str), key: &str| -> Result<String> {
        match l.split_once(' ') {
            Some((k, v)) if k == key => Ok(v.trim().to_string()),
            _ if l.trim() == key => Ok(String::new()),
            _ => bail!("{d}:{ln}: expected `{key} …`, found {l:?}"),
        }
    };
    let name = field(next("name")?, "name")?;
    let rule = field(next("rule")?, "rule")?;
    let selection = field(next("selection")?, "selection")?;
    let cl = next("candidates")?;
    let candidates = text::int(path, cl.0, 2, &field(cl, "candidates")?)?;
    let sl = next("scenarios")?;
    let n = text::int(path, sl.0, 2, &field(sl, "scenarios")?)?;
    ensure!(candidates >= 0 && n >= 0, "{d}:{}: negative count", sl.0);
    let coord = |ln: usize, c: usize, x: &str, y: &str| -> Result<Option<[f64; 2]>> {
        if x == "-" && y == "-" {
            return Ok(None);
        }
        Ok(Some([text::num(path, ln, c, x)?, text::num(path, ln, c + 1, y)?]))
    };
    let mut scenarios = Vec::with_capacity(n.min(100_000) as usize);
    for k in 0..n {
        let (ln, l) = next(&format!("scenario {k}"))?;
        let t = text::tokens(path, ln, l, 10, false)?;
        ensure!(t[0] == "scenario", "{d}:{ln}: expected `scenario …`, found {l:?}");
        let source = t[1].to_string();
        let robot_id = text::int(path, ln, 3, t[2])?;
        let k0 = text::int(path, ln, 4, t[3])?;
        let f = |c: usize| text::num(path, ln, c + 1, t[c]);
        let (start, heading, goal) = ([f(4)?, f(5)?], f(6)?, [f(7)?, f(8)?]);
        let n_agents = text::int(path, ln, 10, t[9])?;
        ensure!(n_agents >= 0, "{d}:{ln}: negative agent count");
        let (ln, l) = next(&format!("the path of scenario {k}"))?;
        let t = text::tokens(path, ln, l, 1 + 2 * (STEPS + 1), false)?;
        ensure!(t[0] == "path", "{d}:{ln}: expected `path …`, found {l:?}");
        let mut robot_path = Vec::with_capacity(STEPS + 1);
        for i in 0..=STEPS {
            let Some(p) = coord(ln, 2 + 2 * i, t[1 + 2 * i], t[2 + 2 * i])? else {
                bail!("{d}:{ln}: the robot path has no position at step {i}")
            };
            robot_path.push(p);
        }
        let mut agents = Vec::with_capacity(n_agents as usize);
        for j in 0..n_agents {
            let (ln, l) = next(&format!("agent {j} of scenario {k}"))?;
            let t = text::tokens(path, ln, l, 3 + 2 * (STEPS + 1), false)?;
            ensure!(t[0] == "agent", "{d}:{ln}: expected `agent …`, found {l:?}");
            let id = text::int(path, ln, 2, t[1])?;
            let Some(label) = AgentLabel::from_name(t[2]) else { bail!("{d}:{ln}: unknown label {:?}", t[2]) };
            let mut pos = Vec::with_capacity(STEPS + 1);
            for i in 0..=STEPS {
                pos.push(coord(ln, 4 + 2 * i, t[3 + 2 * i], t[4 + 2 * i])?);
            }
            agents.push(ReplayAgent { id, label, pos });
        }
        scenarios.push(Scenario { source, robot_id, k0, start, heading, goal, robot_path, agents });
    }
    if let Some((ln, l)) = it.next() {
        bail!("{d}:{ln}: unexpected line after {n} scenarios: {l:?}");
    }
    Ok(Suite { name, rule, selection, candidates: candidates as usize, scenarios })
}
