//! `report.html`: a run's Markdown report as one self-contained page, its figures embedded
//! as `data:` URIs, so that it opens in any browser, is attached to a CI job or an e-mail
//! as one file, and loads nothing from anywhere.
//!
//! The Markdown holds text from the scenario file (its name, the notes), so the page is
//! built for hostile text: raw HTML in the Markdown is shown as text, links as their text,
//! an image only if it is one of the run's own figures (any other is named, not read), and
//! a Content-Security-Policy allows no script, no fetch and no image but the embedded ones.

use base64::Engine;
use pulldown_cmark::{CowStr, Event, Options, Parser, Tag, TagEnd};

/// The page's policy: nothing but its own styles and embedded images.
const POLICY: &str = "default-src 'none'; img-src data:; style-src 'unsafe-inline'";

/// The page's styles: readable tables, figures at the width of the page.
const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}th,td{border:1px solid #ccc;padding:0.3em 0.6em;vertical-align:top}\
th{background:#f2f2f2}tr:nth-child(even) td{background:#fafafa}code{background:#f2f2f2;padding:0 0.2em}\
img{max-width:100%;height:auto;display:block;margin:1em 0;border:1px solid #ddd}h1{font-size:1.6em}";

/// The page of `markdown` under `title`. An image whose target is one of `figures` is
/// embedded from the PNG bytes `read` gives for it (a figure it cannot read is named in
/// its place); any other image, raw HTML and links are shown as text.
pub fn page(title: &str, markdown: &str, figures: &[String], read: impl Fn(&str) -> Option<Vec<u8>>) -> String {
    let mut events = Vec::new();
    // inside an image that is not embedded: its alt text is dropped with it
    let mut skipping = 0usize;
    for event in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        match event {
            Event::Start(Tag::Image {
                link_type,
                dest_url,
                title,
                id,
            }) => {
                let embedded = figures
                    .iter()
                    .any(|f| *f == *dest_url)
                    .then(|| read(&dest_url))
                    .flatten()
                    .map(|bytes| format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes)));
                match embedded {
                    Some(uri) if skipping == 0 => events.push(Event::Start(Tag::Image {
                        link_type,
                        dest_url: CowStr::from(uri),
                        title,
                        id,
                    })),
                    _ => {
                        if skipping == 0 {
                            events.push(Event::Text(CowStr::from(format!("[figure not embedded: {dest_url}]"))));
                        }
                        skipping += 1;
                    }
                }
            }
            Event::End(TagEnd::Image) if skipping > 0 => skipping -= 1,
            _ if skipping > 0 => {}
            Event::Start(Tag::Link { .. }) | Event::End(TagEnd::Link) => {}
            Event::Html(text) | Event::InlineHtml(text) => events.push(Event::Text(text)),
            other => events.push(other),
        }
    }
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, events.into_iter());
    let mut title_text = String::new();
    pulldown_cmark::html::push_html(&mut title_text, std::iter::once(Event::Text(CowStr::from(title))));
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"{POLICY}\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title_text}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n"
    )
}

#[cfg(test)]
mod tests {
    use super::page;

    #[test]
    fn figures_are_embedded_and_hostile_text_stays_text() {
        let md = "# cfbs report: <script>alert(1)</script>\n\n| a | b |\n|---|---|\n| 1 | <img src=x onerror=alert(2)> |\n\n\
                  [a link](javascript:alert(3))\n\n![v.png](v.png)\n\n![secret](../../etc/secret.png)\n\n![gone.png](gone.png)\n";
        let figures = vec!["v.png".to_string(), "gone.png".to_string()];
        let html = page("<b>t</b>", md, &figures, |name| {
            (name == "v.png").then(|| vec![0x89, b'P', b'N', b'G'])
        });
        assert!(html.contains("<title>&lt;b&gt;t&lt;/b&gt;</title>"), "{html}");
        assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;"), "{html}");
        assert!(html.contains("&lt;img src=x onerror=alert(2)&gt;"), "{html}");
        assert!(
            !html.contains("<script") && !html.contains("javascript:") && !html.contains("<a "),
            "{html}"
        );
        assert!(html.contains("<table>"), "{html}");
        assert!(html.contains("src=\"data:image/png;base64,iVBORw==\""), "{html}");
        assert!(html.contains("[figure not embedded: ../../etc/secret.png]"), "{html}");
        assert!(html.contains("[figure not embedded: gone.png]"), "{html}");
        assert_eq!(html.matches("<img").count(), 1, "{html}");
        assert!(html.contains("Content-Security-Policy"));
    }
}
