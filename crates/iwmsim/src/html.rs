//! A report page: the Markdown a study writes (headings, paragraphs, lists, pipe tables, figures,
//! links, emphasis and code) as one self-contained HTML file that opens offline: the style is
//! inline, the figures and data are linked relative to the page, and a few lines of script say
//! on the page which figures did not load (so a page opened away from its folder tells why).

/// Escapes text for HTML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Inline Markdown: `code`, ![image](src), [link](href), **bold**, *italic*.
fn inline(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('`')
            && let Some(end) = r.find('`')
        {
            out.push_str(&format!("<code>{}</code>", esc(&r[..end])));
            rest = &r[end + 1..];
            continue;
        }
        let image = rest.starts_with("![");
        if (image || rest.starts_with('['))
            && let Some(close) = rest.find("](")
            && let Some(end) = rest[close..].find(')')
        {
            let text = &rest[if image { 2 } else { 1 }..close];
            let href = &rest[close + 2..close + end];
            if image {
                out.push_str(&format!(r#"<img src="{}" alt="{}" loading="eager">"#, esc(href), esc(text)));
            } else {
                out.push_str(&format!(r#"<a href="{}">{}</a>"#, esc(href), inline(text)));
            }
            rest = &rest[close + end + 1..];
            continue;
        }
        if let Some(r) = rest.strip_prefix("**")
            && let Some(end) = r.find("**")
        {
            out.push_str(&format!("<strong>{}</strong>", inline(&r[..end])));
            rest = &r[end + 2..];
            continue;
        }
        if let Some(r) = rest.strip_prefix('*')
            && !r.starts_with(' ')
            && let Some(end) = r.find('*')
        {
            out.push_str(&format!("<em>{}</em>", inline(&r[..end])));
            rest = &r[end + 1..];
            continue;
        }
        let c = rest.chars().next().unwrap_or(' ');
        out.push_str(&esc(&c.to_string()));
        rest = &rest[c.len_utf8()..];
    }
    out
}

fn cells(line: &str) -> Vec<String> {
    line.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect()
}

/// The body of a Markdown document as HTML.
pub fn markdown_body(md: &str) -> String {
    let mut out = String::new();
    let lines: Vec<&str> = md.lines().collect();
    let mut i = 0;
    let mut para: Vec<&str> = Vec::new();
    let flush = |para: &mut Vec<&str>, out: &mut String| {
        if !para.is_empty() {
            let text = para.join(" ");
            // A paragraph that is one image is a figure; its caption follows in italics.
            if text.starts_with("![") && text.ends_with(')') && !text[2..].contains("![") {
                out.push_str(&format!("<figure>{}</figure>\n", inline(&text)));
            } else {
                out.push_str(&format!("<p>{}</p>\n", inline(&text)));
            }
            para.clear();
        }
    };
    while i < lines.len() {
        let line = lines[i];
        let t = line.trim();
        if t.is_empty() {
            flush(&mut para, &mut out);
        } else if let Some(level) = (1..=4).find(|&n| t.starts_with(&format!("{} ", "#".repeat(n)))) {
            flush(&mut para, &mut out);
            let text = t[level + 1..].trim();
            let id: String = text.to_lowercase().chars().map(|c| if c.is_alphanumeric() { c } else { '-' }).collect();
            out.push_str(&format!("<h{level} id=\"{}\">{}</h{level}>\n", esc(&id), inline(text)));
        } else if t.starts_with('|') && lines.get(i + 1).is_some_and(|l| l.trim().starts_with("|-") || l.trim().starts_with("|:")) {
            flush(&mut para, &mut out);
            out.push_str("<table>\n<thead><tr>");
            for c in cells(t) {
                out.push_str(&format!("<th>{}</th>", inline(&c)));
            }
            out.push_str("</tr></thead>\n<tbody>\n");
            i += 2;
            while i < lines.len() && lines[i].trim().starts_with('|') {
                out.push_str("<tr>");
                for c in cells(lines[i]) {
                    out.push_str(&format!("<td>{}</td>", inline(&c)));
                }
                out.push_str("</tr>\n");
                i += 1;
            }
            out.push_str("</tbody></table>\n");
            continue;
        } else if let Some(item) = t.strip_prefix("- ") {
            flush(&mut para, &mut out);
            out.push_str("<ul>\n");
            out.push_str(&format!("<li>{}</li>\n", inline(item)));
            i += 1;
            while i < lines.len()
                && let Some(item) = lines[i].trim().strip_prefix("- ")
            {
                out.push_str(&format!("<li>{}</li>\n", inline(item)));
                i += 1;
            }
            out.push_str("</ul>\n");
            continue;
        } else {
            para.push(t);
        }
        i += 1;
    }
    flush(&mut para, &mut out);
    out
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:60em;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}\
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:2em;border-bottom:1px solid #ddd}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em}th,td{border:1px solid #ccc;padding:2px 7px;text-align:left}th{background:#f3f3f3}\
figure{margin:1.5em 0}figure img{max-width:100%;max-height:36em;height:auto;border:1px solid #eee}code{background:#f5f5f5;padding:0 3px}\
#missing{display:none;background:#fde2e2;border:1px solid #d33;padding:.5em 1em}";

/// Says on the page which figures did not load, and records the count on `<body>`.
const CHECK: &str = "window.addEventListener('load',function(){var imgs=document.images,bad=[];\
for(var i=0;i<imgs.length;i++){if(!(imgs[i].complete&&imgs[i].naturalWidth>0))bad.push(imgs[i].getAttribute('src'));}\
document.body.setAttribute('data-images',imgs.length);document.body.setAttribute('data-images-missing',bad.length);\
if(bad.length){var m=document.getElementById('missing');m.style.display='block';\
m.textContent=bad.length+' figure(s) did not load ('+bad.join(', ')+'): open this page from its folder, beside figures/.';}});";

/// A whole HTML page of the Markdown document `md`, titled `title`.
pub fn page(title: &str, md: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
<title>{}</title><style>{STYLE}</style></head>\n<body>\n<div id=\"missing\"></div>\n{}<script>{CHECK}</script>\n</body></html>\n",
        esc(title),
        markdown_body(md)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_becomes_html() {
        let md = "# Title\n\nSome *text* with `code` and **bold**, [a link](tables/x.csv).\n\n| a | b |\n|---|---|\n| 1 | <2 |\n\n- one\n- two\n\n![Fig. 1: x](figures/f.png)\n\n*Fig. 1: x* ([SVG](figures/f.svg))\n";
        let h = markdown_body(md);
        assert!(h.contains("<h1 id=\"title\">Title</h1>"));
        assert!(h.contains("<em>text</em>") && h.contains("<code>code</code>") && h.contains("<strong>bold</strong>"));
        assert!(h.contains(r#"<a href="tables/x.csv">a link</a>"#));
        assert!(h.contains("<th>a</th><th>b</th>") && h.contains("<td>&lt;2</td>"));
        assert!(h.contains("<ul>\n<li>one</li>\n<li>two</li>\n</ul>"));
        assert!(h.contains(r#"<figure><img src="figures/f.png" alt="Fig. 1: x" loading="eager"></figure>"#), "{h}");
        let p = page("t", md);
        assert!(p.starts_with("<!DOCTYPE html>") && p.contains("data-images-missing") && !p.contains("http"));
    }
}
