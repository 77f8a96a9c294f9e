//! End-to-end tests of `duet report` and `duet compile --emit dot`.
//!
//! - The report of every demo is well-formed XML (the page is XHTML-compatible markup), holds
//!   every section, and is the same bytes on a second run.
//! - Headless Chromium opens the report of a demo: no console message at all (the page runs no
//!   script and its Content-Security-Policy blocks every fetch, so any message is an error),
//!   every section present and non-empty in the DOM after load, and a screenshot saved under
//!   the test's temporary folder. Two control pages prove the console check sees errors. With
//!   `CI=true` a missing `chromium` fails the test. `DUET_BOOK_IMAGES=1` also writes the book's
//!   screenshots (book/src/images/report-*.png).
//! - Hostile entity names (tests/data/csv/hostile_names.csv) are escaped.
//! - The DOT of a few demos is an insta snapshot (`report__dot_*`).

// A test that cannot run its command should stop right there.
#![allow(clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{chromium, demos, duet, missing_tool, root, snapshot_name};
use duet_report::SECTIONS;

fn scratch(name: &str) -> PathBuf {
    let folder = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report");
    std::fs::create_dir_all(&folder).expect("scratch folder");
    folder.join(name)
}

/// Runs `duet report INPUT -o OUT` and returns the page.
fn report(input: &str, out: &Path) -> String {
    let run = duet(&["report", input, "-o", &out.to_string_lossy()]);
    assert_eq!(run.status, 0, "duet report {input}: {}", run.stderr);
    std::fs::read_to_string(out).expect("the report")
}

/// Parses the page as XML: every element closed in order, every entity known.
fn assert_well_formed(html: &str, what: &str) {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(html);
    reader.config_mut().check_end_names = true;
    let mut stack: Vec<String> = Vec::new();
    let mut elements = 0;
    loop {
        match reader.read_event() {
            Ok(Event::Start(start)) => {
                elements += 1;
                let name = start.name();
                let name: &str = name.as_ref();
                stack.push(name.to_owned());
            }
            Ok(Event::End(_)) => {
                stack.pop();
            }
            Ok(Event::Empty(_)) => elements += 1,
            Ok(Event::GeneralRef(reference)) => {
                // Every entity reference must be one XML knows (or numeric).
                let name = reference.into_inner().into_owned();
                assert!(
                    ["amp", "lt", "gt", "quot", "apos"].contains(&name.as_str())
                        || name.starts_with('#'),
                    "{what}: unknown entity &{name};"
                );
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(error) => panic!(
                "{what}: not well-formed at byte {}: {error}",
                reader.buffer_position()
            ),
        }
    }
    assert!(stack.is_empty(), "{what}: unclosed {stack:?}");
    assert!(elements > 100, "{what}: only {elements} elements");
}

#[test]
fn every_demo_report_is_well_formed_complete_and_deterministic() {
    let demos = demos();
    assert_eq!(demos.len(), 11, "one demo per scenario: {demos:?}");
    for input in demos {
        let demo = input.rsplit('/').next().unwrap_or_default();
        let html = report(&input, &scratch(&format!("{demo}.html")));
        assert_well_formed(&html, demo);
        for id in SECTIONS {
            assert!(
                html.contains(&format!("<section id=\"{id}\">")),
                "{demo}: no section {id}"
            );
        }
        assert!(html.contains("truth: mode"), "{demo}: no truth bar");
        // Every demo lifts something: its stretches in the air are shaded, and no hand loses
        // a hold (a red band would be one).
        assert!(
            html.contains("class=\"band-air\""),
            "{demo}: no stretch in the air"
        );
        assert!(
            !html.contains("class=\"band-unheld\""),
            "{demo}: an object in the air that no hand holds"
        );
        assert!(
            !html.contains(" src=") && !html.contains("href=\"http"),
            "{demo}: the page loads something"
        );
        let again = report(&input, &scratch(&format!("{demo}.again.html")));
        assert!(html == again, "{demo}: two runs differ");
    }
}

#[test]
fn hostile_names_are_escaped() {
    let html = report("tests/data/csv/hostile_names.csv", &scratch("hostile.html"));
    assert_well_formed(&html, "hostile_names.csv");
    assert!(!html.contains('\u{1b}'), "a raw escape character");
    assert!(
        html.contains("\u{241b}[31m"),
        "the escape is shown as a control picture"
    );
    // The entity `</TreeNodesModel>"&` and the one with a newline in its name.
    assert!(!html.contains("</TreeNodesModel>"));
    assert!(html.contains("&lt;/TreeNodesModel&gt;&quot;&amp;"));
    assert!(html.contains("evil\u{240a}name"));
}

/// Runs headless Chromium on a page with `extra` arguments; returns (stdout, console lines).
fn browse(chromium: &Path, page: &Path, extra: &[&str]) -> (String, Vec<String>) {
    let profile = scratch(&format!(
        "profile-{}",
        page.file_name()
            .map_or("x".into(), |n| n.to_string_lossy().into_owned())
    ));
    let output = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-dev-shm-usage",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    assert!(
        output.status.success(),
        "chromium failed on {}",
        page.display()
    );
    let console = String::from_utf8_lossy(&output.stderr)
        .lines()
        .filter(|line| line.contains(":CONSOLE"))
        .map(str::to_owned)
        .collect();
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        console,
    )
}

/// The page cut down to its head and one section, for the book's screenshots.
fn only_section(html: &str, id: &str) -> String {
    let head = html.split("<header>").next().unwrap_or(html);
    let start = html
        .find(&format!("<section id=\"{id}\">"))
        .expect("section");
    let end = html[start..].find("</section>").expect("section end") + start + 10;
    format!("{head}{}</body>\n</html>\n", &html[start..end])
}

#[test]
fn chromium_renders_the_report_without_console_errors() {
    let Some(chromium) = chromium() else {
        return missing_tool("chromium");
    };
    // The console check must see a blocked fetch and a script's error.
    let control = scratch("control.html");
    std::fs::write(
        &control,
        "<!DOCTYPE html><html><head><meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'\"/></head><body><img src=\"http://example.invalid/a.png\"/></body></html>",
    )
    .expect("control page");
    assert!(!browse(&chromium, &control, &["--dump-dom"]).1.is_empty());
    let control = scratch("control2.html");
    std::fs::write(
        &control,
        "<!DOCTYPE html><html><body><script>console.error('boom')</script></body></html>",
    )
    .expect("control page");
    assert!(!browse(&chromium, &control, &["--dump-dom"]).1.is_empty());

    let page = scratch("pan_cover.html");
    let html = report("examples/demos/pan_cover.csv", &page);
    let (dom, console) = browse(&chromium, &page, &["--dump-dom"]);
    assert!(console.is_empty(), "console messages: {console:#?}");
    for id in SECTIONS {
        let start = dom
            .find(&format!("<section id=\"{id}\">"))
            .unwrap_or_else(|| panic!("no section {id} in the DOM"));
        let end = dom[start..].find("</section>").expect("section end") + start;
        let body = &dom[start..end];
        let after_title = body.split("</h2>").nth(1).unwrap_or("");
        assert!(
            ["<svg", "<table", "<pre", "<p", "<ul"]
                .iter()
                .any(|tag| after_title.contains(tag)),
            "section {id} is empty in the DOM"
        );
    }
    // Charts and diagrams made it into the DOM.
    assert!(dom.matches("<svg").count() > 20);
    let shot = scratch("pan_cover.png");
    let _ = std::fs::remove_file(&shot);
    browse(
        &chromium,
        &page,
        &[
            "--window-size=1280,2400",
            &format!("--screenshot={}", shot.display()),
        ],
    );
    let bytes = std::fs::read(&shot).expect("a screenshot");
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 20_000);

    if std::env::var("DUET_BOOK_IMAGES").as_deref() == Ok("1") {
        let images = root().join("book/src/images");
        std::fs::create_dir_all(&images).expect("images folder");
        for (id, height) in [
            ("timeline", 560),
            ("mutual-information", 560),
            ("object-object", 620),
            ("scene-graphs", 760),
            ("behaviour-tree", 900),
        ] {
            let part = scratch(&format!("part-{id}.html"));
            std::fs::write(&part, only_section(&html, id)).expect("part page");
            browse(
                &chromium,
                &part,
                &[
                    &format!("--window-size=1100,{height}"),
                    &format!(
                        "--screenshot={}",
                        images.join(format!("report-{id}.png")).display()
                    ),
                ],
            );
        }
    }
}

#[test]
fn dot_of_plans_and_scene_graphs() {
    for demo in ["pan_cover.csv", "handover.csv", "tray.mcap"] {
        let run = duet(&[
            "compile",
            &format!("examples/demos/{demo}"),
            "--emit",
            "dot",
        ]);
        assert_eq!(run.status, 0, "{demo}: {}", run.stderr);
        let dot = run.stdout;
        assert!(dot.starts_with("digraph plan {"));
        assert!(dot.contains("digraph scene {"));
        assert_eq!(dot.matches('{').count(), dot.matches('}').count());
        insta::assert_snapshot!(format!("dot_{}", snapshot_name(demo)), dot);
    }
}
