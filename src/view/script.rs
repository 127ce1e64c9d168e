//! Scripted sessions (`ptkit view --script FILE`): one step per line, `#` comments.
//! Each step waits until the window shows the frame of the state it produced, so a
//! `screenshot` always captures what the previous steps asked for.
//!
//! ```text
//! rotate DAZ DEL          orbit by degrees (azimuth, elevation)
//! zoom FACTOR             multiply the zoom
//! pan DX DY               pan by pixels
//! method NAME             average-colour | average-scalar | partial-pre | pre-integrated
//! order NAME              still order: centroid | slab | mpvonc | power
//! moving-order NAME       order while the camera moves
//! tf-load SPEC            a TF spec as `ptkit render --tf` takes it
//! tf-point I S R G B TAU  set control point I (I = count appends one)
//! tf-save PATH            write the TF (ptkit JSON)
//! oracle                  compute the oracle images for this view and wait for them
//! heatmap off|l2|l3|l4    show an error level over the image (runs the oracle if needed)
//! frames N [rotate|tf]     N frames, each after a 360/N° turn (moving order) or after a
//!                         TF edit (τ × 1.01, camera still): timing, one JSON line
//! screenshot PATH         capture the X screen (xwd) + PATH.json (view, TF, image rect)
//! quit
//! ```

use crate::file_error::FileError;
use crate::order::Order;
use crate::{Method, TfPoint};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    Rotate(f64, f64),
    Zoom(f64),
    Pan(f64, f64),
    Method(Method),
    Order(Order),
    MovingOrder(Order),
    TfLoad(String),
    TfPoint(usize, TfPoint),
    TfSave(PathBuf),
    Oracle,
    Heatmap(Option<super::oracle_worker::Level>),
    /// N frames, each after a rotation (`true`) or after a TF edit with the camera still.
    Frames(usize, bool),
    Screenshot(PathBuf),
    Quit,
}

/// A step with the line it came from (for error messages).
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub number: usize,
    pub step: Step,
}

pub fn parse_order(s: &str) -> Result<Order, String> {
    Order::ALL
        .into_iter()
        .find(|o| o.name() == s)
        .ok_or_else(|| format!("unknown order `{s}` (expected centroid, slab, mpvonc or power)"))
}

fn parse_step(words: &[&str]) -> Result<Step, String> {
    let num = |i: usize| -> Result<f64, String> {
        let w = words
            .get(i)
            .ok_or_else(|| format!("`{}` needs {} arguments", words[0], i))?;
        let v: f64 = w.parse().map_err(|_| format!("`{w}` is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("`{w}` is not finite"))
        }
    };
    let arity = |n: usize| -> Result<(), String> {
        if words.len() == n + 1 {
            Ok(())
        } else {
            Err(format!(
                "`{}` takes {n} argument(s), got {}",
                words[0],
                words.len() - 1
            ))
        }
    };
    let step = match words[0] {
        "rotate" => {
            arity(2)?;
            Step::Rotate(num(1)?, num(2)?)
        }
        "zoom" => {
            arity(1)?;
            let f = num(1)?;
            if f <= 0.0 {
                return Err(format!("zoom factor must be positive, got {f}"));
            }
            Step::Zoom(f)
        }
        "pan" => {
            arity(2)?;
            Step::Pan(num(1)?, num(2)?)
        }
        "method" => {
            arity(1)?;
            let m: Method = words[1].parse()?;
            if m == Method::Exact {
                return Err("method `exact` is the oracle's; the GPU draws the other four".into());
            }
            Step::Method(m)
        }
        "order" => {
            arity(1)?;
            Step::Order(parse_order(words[1])?)
        }
        "moving-order" => {
            arity(1)?;
            Step::MovingOrder(parse_order(words[1])?)
        }
        "tf-load" => {
            arity(1)?;
            Step::TfLoad(words[1].to_string())
        }
        "tf-point" => {
            arity(6)?;
            let i = words[1]
                .parse::<usize>()
                .map_err(|_| format!("`{}` is not a point index", words[1]))?;
            Step::TfPoint(
                i,
                TfPoint {
                    s: num(2)?,
                    k: [num(3)?, num(4)?, num(5)?],
                    tau: num(6)?,
                },
            )
        }
        "tf-save" => {
            arity(1)?;
            Step::TfSave(PathBuf::from(words[1]))
        }
        "oracle" => {
            arity(0)?;
            Step::Oracle
        }
        "heatmap" => {
            arity(1)?;
            use super::oracle_worker::Level;
            Step::Heatmap(match words[1] {
                "off" => None,
                "l2" => Some(Level::L2),
                "l3" => Some(Level::L3),
                "l4" => Some(Level::L4),
                w => return Err(format!("heatmap takes off, l2, l3 or l4, got `{w}`")),
            })
        }
        "frames" => {
            if words.len() == 3 && !matches!(words[2], "rotate" | "tf") {
                return Err(format!("frames takes `rotate` or `tf`, got `{}`", words[2]));
            }
            if words.len() != 3 {
                arity(1)?;
            }
            let n = words[1]
                .parse::<usize>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| format!("`{}` is not a positive frame count", words[1]))?;
            Step::Frames(n, words.get(2) != Some(&"tf"))
        }
        "screenshot" => {
            arity(1)?;
            Step::Screenshot(PathBuf::from(words[1]))
        }
        "quit" => {
            arity(0)?;
            Step::Quit
        }
        w => return Err(format!("unknown step `{w}`")),
    };
    Ok(step)
}

/// Parses a script; errors name the file and line.
pub fn parse(text: &str, file: &Path) -> super::Result<Vec<Line>> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let step = parse_step(&words).map_err(|message| super::ViewError::Script {
            file: file.to_path_buf(),
            line: i + 1,
            message,
        })?;
        out.push(Line {
            number: i + 1,
            step,
        });
    }
    Ok(out)
}

pub fn load(file: &Path) -> super::Result<Vec<Line>> {
    let text = std::fs::read_to_string(file).map_err(|cause| FileError::Read {
        path: file.to_path_buf(),
        cause,
    })?;
    parse(&text, file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_step_and_names_the_bad_line() {
        let text = "# a comment\nrotate 10 -5\nzoom 1.5 # inline\npan 3 4\nmethod average-scalar\n\
                    order slab\nmoving-order centroid\ntf-load builtin:peaks\ntf-point 1 0.5 1 0 0 2.5\n\
                    tf-save t.json\noracle\nheatmap l3\nheatmap off\nframes 8\nframes 3 tf\nscreenshot a.xwd\nquit\n";
        let steps = parse(text, Path::new("s.txt")).expect("parses");
        assert_eq!(steps.len(), 16);
        assert_eq!(steps[12].step, Step::Frames(8, true));
        assert_eq!(steps[13].step, Step::Frames(3, false));
        assert!(parse("frames 3 spin\n", Path::new("s")).is_err());
        assert_eq!(
            steps[0],
            Line {
                number: 2,
                step: Step::Rotate(10.0, -5.0)
            }
        );
        assert_eq!(steps[3].step, Step::Method(Method::AverageScalar));
        assert_eq!(
            steps[7].step,
            Step::TfPoint(
                1,
                TfPoint {
                    s: 0.5,
                    k: [1.0, 0.0, 0.0],
                    tau: 2.5
                }
            )
        );
        let e = parse("rotate 1\n", Path::new("s.txt")).expect_err("arity");
        assert!(
            e.to_string().starts_with("s.txt:1: `rotate` takes 2"),
            "{e}"
        );
        let e = parse("zoom 2\nspin 3\n", Path::new("s.txt")).expect_err("unknown");
        assert_eq!(e.to_string(), "s.txt:2: unknown step `spin`");
        assert!(parse("method exact\n", Path::new("s")).is_err());
        assert!(parse("zoom nan\n", Path::new("s")).is_err());
    }
}
