//! The platform outputs: the binary pose/legs packet byte for byte, the text template's
//! rendering and its typed refusals.

use mca_cueing::MotionCommand;
use mca_live::ChannelSet;
use mca_live::safety::Mode;
use mca_live::sink::{
    CobsPose, OutputFormat, OutputKind, PlatformOutput, Template, TemplateError, TextScale,
    decode_output, map_to_int,
};

fn output() -> PlatformOutput {
    PlatformOutput {
        step: 0x0102_0304,
        t: 2.5,
        mode: Mode::Active,
        command: MotionCommand {
            a: [0.3, 0.0, 0.0],
            w: [0.0, -0.01, 0.0],
        },
        pose: [0.05, 0.0, 0.0, 0.0, -0.02, 0.0],
        legs: [0.9, 1.0, 1.05, 1.1, 1.2, 1.25],
    }
}

#[test]
fn binary_packets_byte_exact() {
    let o = output();
    for (fmt, kind, values) in [
        (OutputFormat::Pose, 1u8, o.pose),
        (OutputFormat::Legs, 2u8, o.legs),
    ] {
        let mut buf = Vec::new();
        fmt.encode(&o, &mut buf);
        let mut want = b"MCAO".to_vec();
        want.extend_from_slice(&[1, 0, kind, 0, 0x04, 0x03, 0x02, 0x01, 2, 0, 0, 0]);
        want.extend_from_slice(&2.5f64.to_le_bytes());
        for v in values {
            want.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(buf, want);
        assert_eq!(buf.len(), 72);
        let d = decode_output(&buf).unwrap();
        assert_eq!(
            (d.kind, d.seq, d.mode, d.t, d.values),
            (u16::from(kind), 0x0102_0304, 2, 2.5, values)
        );
    }
}

#[test]
fn text_template_maps_onto_integer_ranges() {
    let scale = TextScale::default(); // x ±0.15 m, pitch ±0.1047 rad, legs 0.85–1.25 m
    let t = Template::parse("A{l1}B{l2}C{l3}D{l4}E{l5}F{l6}\\r\\n", (0, 4095)).unwrap();
    let mut buf = Vec::new();
    let o = output();
    t.render(&o.pose, &o.legs, &scale, &mut buf);
    let n = |l: f64| map_to_int(l, 0.85, 1.25, 0, 4095);
    let want = format!(
        "A{}B{}C{}D{}E{}F{}\r\n",
        n(0.9),
        n(1.0),
        n(1.05),
        n(1.1),
        n(1.2),
        n(1.25)
    );
    assert_eq!(String::from_utf8(buf.clone()).unwrap(), want);
    assert_eq!(n(1.25), 4095);
    assert_eq!(n(0.85), 0);
    assert_eq!(n(1.05), 2048); // 2047.5 rounds up
    // Pose axes, per-placeholder ranges (also negative), literal braces, clamping.
    let t = Template::parse("{{{x:-1000:1000}}} {pitch:0:255} {surge}\\t{yaw}", (0, 100)).unwrap();
    let pose = [0.075, 0.0, 0.0, 0.0, 1.0, 0.0];
    t.render(&pose, &o.legs, &scale, &mut buf);
    assert_eq!(String::from_utf8(buf).unwrap(), "{500} 255 75\t50");
}

#[test]
fn bad_templates_are_refused_with_typed_errors() {
    let r = (0, 1023);
    assert_eq!(Template::parse("", r), Err(TemplateError::Empty));
    assert_eq!(
        Template::parse("hello", r),
        Err(TemplateError::NoPlaceholder)
    );
    assert_eq!(
        Template::parse("A{l1", r),
        Err(TemplateError::Unclosed { at: 1 })
    );
    assert_eq!(
        Template::parse("A{l1{l2}", r),
        Err(TemplateError::Unclosed { at: 1 })
    );
    assert_eq!(
        Template::parse("A{l1}}", r),
        Err(TemplateError::StrayClose { at: 5 })
    );
    assert_eq!(
        Template::parse("A{l7}", r),
        Err(TemplateError::UnknownPlaceholder {
            name: "l7".into(),
            at: 1
        })
    );
    assert!(matches!(
        Template::parse("{l1:10:5}", r),
        Err(TemplateError::BadRange { placeholder: Some(p), .. }) if p == "l1"
    ));
    assert!(matches!(
        Template::parse("{l1:a:5}", r),
        Err(TemplateError::BadRange { .. })
    ));
    assert!(matches!(
        Template::parse("{l1}", (5, 5)),
        Err(TemplateError::BadRange {
            placeholder: None,
            ..
        })
    ));
    assert_eq!(
        Template::parse("{l1}\\q", r),
        Err(TemplateError::BadEscape { escape: 'q', at: 4 })
    );
    assert_eq!(
        Template::parse("{l1}\\", r),
        Err(TemplateError::BadEscape { escape: ' ', at: 4 })
    );
    // The messages name the problem.
    let e = Template::parse("A{foo}", r).unwrap_err().to_string();
    assert!(e.contains("`{foo}`") && e.contains("l1"), "{e}");
}

/// The kind of each format is the one it encodes (the binary packet's kind field; a text
/// template's rendering; a COBS frame's delimiter), and each kind's name reads back through serde.
#[test]
fn output_kinds_name_the_format_and_read_back() {
    let o = output();
    let scale = TextScale::default();
    let text = Template::parse("{x}", (0, 100)).unwrap();
    let formats = [
        OutputFormat::Pose,
        OutputFormat::Legs,
        OutputFormat::Text(text, scale),
        OutputFormat::Cobs(CobsPose::new((0, 4094), scale).unwrap()),
    ];
    for f in &formats {
        let mut buf = Vec::new();
        f.encode(&o, &mut buf);
        let k = f.kind();
        match k {
            OutputKind::Pose | OutputKind::Legs => {
                let want = if k == OutputKind::Pose { 1 } else { 2 };
                assert_eq!(decode_output(&buf).unwrap().kind, want);
            }
            OutputKind::Text => assert!(buf.iter().all(u8::is_ascii_digit)),
            OutputKind::Cobs => assert_eq!(buf.last(), Some(&0)),
        }
    }
    let kinds: Vec<OutputKind> = formats.iter().map(OutputFormat::kind).collect();
    assert_eq!(kinds, OutputKind::ALL);
    for k in OutputKind::ALL {
        let json = serde_json::to_string(&k).unwrap();
        assert_eq!(json, format!("\"{}\"", k.as_str()));
        assert_eq!(serde_json::from_str::<OutputKind>(&json).unwrap(), k);
    }
    for c in [ChannelSet::Six, ChannelSet::Longitudinal] {
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(json, format!("\"{}\"", c.as_str()));
        assert_eq!(serde_json::from_str::<ChannelSet>(&json).unwrap(), c);
    }
    assert!(serde_json::from_str::<OutputKind>("\"udp\"").is_err());
}
