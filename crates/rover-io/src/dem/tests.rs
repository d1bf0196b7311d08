//! Each reader on small files written here, and its errors on truncated or inconsistent ones.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use rover_physics::terrain::HeightMap;
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

use super::*;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rover-io-dem-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(path: &Path, bytes: &[u8]) {
    std::fs::write(path, bytes).unwrap();
}

fn err(r: Result<HeightMap>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// The 4 × 3 test raster, north row first: value = 10·row + col.
fn raster() -> Vec<f64> {
    (0..3)
        .flat_map(|r| (0..4).map(move |c| f64::from(10 * r + c)))
        .collect()
}

/// Check a map read from the test raster with pixel-centre origin (x_west, y_north) and
/// spacing (dx, dy), scaled by `a` and offset by `b`.
fn check_raster(m: &HeightMap, x_west: f64, y_north: f64, dx: f64, dy: f64, a: f64, b: f64) {
    let g = m.grid();
    assert_eq!((g.nx(), g.ny()), (4, 3));
    assert_relative_eq!(g.x0_m(), x_west, epsilon = 1e-9);
    assert_relative_eq!(g.y_max_m(), y_north, epsilon = 1e-9);
    assert_relative_eq!(g.dx_m(), dx, epsilon = 1e-12);
    assert_relative_eq!(g.dy_m(), dy, epsilon = 1e-12);
    // Node (col, map row) = raster (col, 2 − map row).
    for j in 0..3 {
        for i in 0..4 {
            let want = a * f64::from(10 * (2 - j as i32) + i as i32) + b;
            assert_relative_eq!(m.node_m(i, j).unwrap(), want, epsilon = 1e-9);
        }
    }
    // North-west pixel centre has raster value 0; going south one pixel adds 10.
    assert_relative_eq!(m.height_m(x_west, y_north).unwrap(), b, epsilon = 1e-9);
    let (gx, gy) = m.gradient(x_west + 0.5 * dx, y_north - 0.5 * dy).unwrap();
    assert_relative_eq!(gx, a / dx, epsilon = 1e-9);
    assert_relative_eq!(gy, -10.0 * a / dy, epsilon = 1e-9);
}

// ---------------------------------------------------------------- ESRI ASCII

fn asc(header: &str, body: &str) -> String {
    format!("{header}{body}")
}

const ASC_HEADER: &str = "ncols 4\nnrows 3\nxllcorner 100.0\nyllcorner 200.0\ncellsize 2.0\nNODATA_value -9999\n";
const ASC_BODY: &str = "0 1 2 3\n10 11 12 13\n20 21 22 23\n";

#[test]
fn esri_ascii_grid_is_read_and_flipped() {
    let d = dir("asc");
    let p = d.join("dem.asc");
    write(&p, asc(ASC_HEADER, ASC_BODY).as_bytes());
    let m = read_dem(&p).unwrap();
    // Corner (100, 200) → south-west centre (101, 201); north row centre y = 201 + 2·2.
    check_raster(&m, 101.0, 205.0, 2.0, 2.0, 1.0, 0.0);
    // Centre-registered and non-square cells, values wrapped over lines.
    let text = "NCOLS 4\nNROWS 3\nXLLCENTER 0\nYLLCENTER 0\nDX 1.0\nDY 0.5\n0 1 2 3 10 11\n12 13 20 21 22 23\n";
    let m = parse_esri_ascii(text, Path::new("x.asc")).unwrap();
    check_raster(&m, 0.0, 1.0, 1.0, 0.5, 1.0, 0.0);
}

#[test]
fn esri_ascii_round_trips_a_generated_terrain_bit_for_bit() {
    use rover_physics::terrain::{self, CraterField, GridSpec};
    let d = dir("asc-roundtrip");
    for (dx, dy) in [(0.1, 0.1), (0.1, 0.07)] {
        let grid = GridSpec::new(-3.3, 12.1, dx, dy, 60, 45).unwrap();
        let mut map = terrain::inclined(grid, 0.05).unwrap();
        let craters = CraterField::lunar(1.0, 0.3, 2.0, 5).unwrap().sample(&grid).unwrap();
        terrain::add_craters(&mut map, &craters);
        let p = d.join("terrain.asc");
        write_esri_ascii(&map, &p).unwrap();
        assert_eq!(read_dem(&p).unwrap(), map);
    }
}

#[test]
fn esri_ascii_errors_name_file_line_and_problem() {
    let p = Path::new("bad.asc");
    let e = err(parse_esri_ascii(
        &asc(ASC_HEADER, "0 1 2 3\n10 11 12 13\n20 21 22\n"),
        p,
    ));
    assert!(
        e.contains("bad.asc") && e.contains("truncated: 11 of 3 × 4 = 12"),
        "{e}"
    );
    let e = err(parse_esri_ascii(
        &asc(ASC_HEADER, "0 1 2 3\n10 x 12 13\n20 21 22 23\n"),
        p,
    ));
    assert!(e.contains("line 8") && e.contains("`x`"), "{e}");
    let e = err(parse_esri_ascii(
        &asc(ASC_HEADER, "0 1 2 3\n10 11 12 13\n20 21 22 23 24\n"),
        p,
    ));
    assert!(e.contains("more than"), "{e}");
    let e = err(parse_esri_ascii(
        &asc(ASC_HEADER, "0 1 2 3\n10 -9999 12 13\n20 21 22 23\n"),
        p,
    ));
    assert!(
        e.contains("1 of 12 pixels have no data") && e.contains("row 1, column 1"),
        "{e}"
    );
    let e = err(parse_esri_ascii(
        &asc("ncols 4\nxllcorner 0\nyllcorner 0\ncellsize 1\n", ASC_BODY),
        p,
    ));
    assert!(e.contains("`nrows` is missing"), "{e}");
    let e = err(parse_esri_ascii(
        &asc(&ASC_HEADER.replace("cellsize 2.0", "cellsize 0"), ASC_BODY),
        p,
    ));
    assert!(e.contains("dx_m"), "{e}");
    let e = err(parse_esri_ascii(
        &asc(&ASC_HEADER.replace("ncols 4", "ncols 4.5"), ASC_BODY),
        p,
    ));
    assert!(e.contains("whole number"), "{e}");
    let e = err(parse_esri_ascii(
        &asc(&ASC_HEADER.replace("ncols 4", "colour 4"), ASC_BODY),
        p,
    ));
    assert!(e.contains("unknown header `colour`"), "{e}");
    let e = err(parse_esri_ascii("", p));
    assert!(e.contains("`ncols` is missing"), "{e}");
    assert!(err(read_esri_ascii(Path::new("/nonexistent/dem.asc"))).contains("/nonexistent/dem.asc"));
}

// ---------------------------------------------------------------- GeoTIFF

/// A GeoTIFF of the test raster as float32 (or int16 scaled by 1), with optional geokeys
/// and nodata.
fn geotiff(int16: bool, keys: Option<&[u16]>, nodata: Option<&str>, tags: bool) -> Vec<u8> {
    let mut buf = Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut buf).unwrap();
        macro_rules! body {
            ($img:expr, $data:expr) => {{
                let mut img = $img;
                if tags {
                    img.encoder()
                        .write_tag(Tag::ModelPixelScaleTag, &[2.0f64, 3.0, 0.0][..])
                        .unwrap();
                    img.encoder()
                        .write_tag(Tag::ModelTiepointTag, &[0.0f64, 0.0, 0.0, 500.0, 900.0, 0.0][..])
                        .unwrap();
                }
                if let Some(k) = keys {
                    img.encoder().write_tag(Tag::GeoKeyDirectoryTag, k).unwrap();
                }
                if let Some(n) = nodata {
                    img.encoder().write_tag(Tag::GdalNodata, n).unwrap();
                }
                img.write_data($data).unwrap();
            }};
        }
        if int16 {
            let data: Vec<i16> = raster().iter().map(|&v| v as i16).collect();
            body!(enc.new_image::<colortype::GrayI16>(4, 3).unwrap(), &data);
        } else {
            let data: Vec<f32> = raster().iter().map(|&v| v as f32).collect();
            body!(enc.new_image::<colortype::Gray32Float>(4, 3).unwrap(), &data);
        }
    }
    buf.into_inner()
}

#[test]
fn geotiff_float32_and_int16_are_read_with_their_georeference() {
    let d = dir("tif");
    let p = d.join("dem.tif");
    write(&p, &geotiff(false, None, None, true));
    // PixelIsArea: tie point (500, 900) is the north-west outer corner.
    check_raster(&read_dem(&p).unwrap(), 501.0, 898.5, 2.0, 3.0, 1.0, 0.0);
    // int16, PixelIsPoint (GTRasterTypeGeoKey 1025 = 2), projected (1024 = 1), metres.
    let keys: [u16; 16] = [1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 2, 3076, 0, 1, 9001];
    let m = decode_geotiff(&geotiff(true, Some(&keys), None, true), Path::new("i16.tif")).unwrap();
    check_raster(&m, 500.0, 900.0, 2.0, 3.0, 1.0, 0.0);
}

#[test]
fn geotiff_errors_are_clear_and_never_panic() {
    let p = Path::new("bad.tif");
    let good = geotiff(false, None, None, true);
    for cut in [0, 4, 8, 20, good.len() / 2, good.len() - 10, good.len() - 1] {
        let e = err(decode_geotiff(&good[..cut], p));
        assert!(e.contains("bad.tif"), "cut at {cut}: {e}");
    }
    let e = err(decode_geotiff(&geotiff(false, None, None, false), p));
    assert!(e.contains("ModelPixelScale") && e.contains("not georeferenced"), "{e}");
    let geographic: [u16; 8] = [1, 1, 0, 1, 1024, 0, 1, 2];
    let e = err(decode_geotiff(&geotiff(false, Some(&geographic), None, true), p));
    assert!(e.contains("geographic"), "{e}");
    let feet: [u16; 8] = [1, 1, 0, 1, 3076, 0, 1, 9002];
    assert!(err(decode_geotiff(&geotiff(false, Some(&feet), None, true), p)).contains("9002"));
    let e = err(decode_geotiff(&geotiff(false, None, Some("12"), true), p));
    assert!(
        e.contains("1 of 12 pixels have no data") && e.contains("row 1, column 2"),
        "{e}"
    );
    assert!(err(decode_geotiff(b"not a tiff at all", p)).contains("not a readable TIFF"));
}

// ---------------------------------------------------------------- PDS3

/// A LOLA-style label for the test raster.
fn label(image: &str, sample_type: &str, bits: u32, scale: &str, extra: &str) -> String {
    format!(
        "PDS_VERSION_ID = PDS3\r\n\
         /* test label */\r\n\
         RECORD_TYPE = FIXED_LENGTH\r\n\
         RECORD_BYTES = 8\r\n\
         ^IMAGE = {image}\r\n\
         OBJECT = IMAGE\r\n\
         \x20 NAME = HEIGHT\r\n\
         \x20 DESCRIPTION = \"Test heights,\r\n\
         \x20   two lines of text.\"\r\n\
         \x20 LINES = 3\r\n\
         \x20 LINE_SAMPLES = 4\r\n\
         \x20 SAMPLE_TYPE = {sample_type}\r\n\
         \x20 SAMPLE_BITS = {bits}\r\n\
         \x20 UNIT = METER\r\n\
         \x20 SCALING_FACTOR = 0.5\r\n\
         \x20 OFFSET = 1737400.\r\n\
         {extra}\
         END_OBJECT = IMAGE\r\n\
         OBJECT = IMAGE_MAP_PROJECTION\r\n\
         \x20 MAP_PROJECTION_TYPE = \"POLAR STEREOGRAPHIC\"\r\n\
         \x20 MAP_SCALE = {scale}\r\n\
         \x20 LINE_PROJECTION_OFFSET = 1.5\r\n\
         \x20 SAMPLE_PROJECTION_OFFSET = 2.0\r\n\
         END_OBJECT = IMAGE_MAP_PROJECTION\r\n\
         END\r\n"
    )
}

fn img_i16_le() -> Vec<u8> {
    raster().iter().flat_map(|&v| (v as i16).to_le_bytes()).collect()
}

#[test]
fn pds3_detached_label_lola_style() {
    let d = dir("pds-detached");
    write(&d.join("LDEM_TEST.IMG"), &img_i16_le());
    write(
        &d.join("LDEM_TEST.LBL"),
        label("\"LDEM_TEST.IMG\"", "LSB_INTEGER", 16, "0.005 <KM/PIXEL>", "").as_bytes(),
    );
    // 5 m pixels; column c at x = (c − 2)·5, row r at y = (1.5 − r)·5.
    for p in [d.join("LDEM_TEST.LBL"), d.join("LDEM_TEST.IMG")] {
        let m = read_dem(&p).unwrap();
        check_raster(&m, -10.0, 7.5, 5.0, 5.0, 0.5, 1_737_400.0);
        let local = m.shifted(-1_737_400.0).unwrap();
        assert_relative_eq!(local.node_m(0, 2).unwrap(), 0.0);
    }
}

#[test]
fn pds3_real_samples_attached_label_and_record_pointer() {
    let d = dir("pds-attached");
    // MSB 32-bit reals, metres per pixel, data at record 101 (800 bytes of label).
    let mut lbl = label("101", "IEEE_REAL", 32, "2.0 <METERS/PIXEL>", "").into_bytes();
    assert!(lbl.len() <= 800);
    lbl.resize(800, b' ');
    let mut file = lbl;
    file.extend(raster().iter().flat_map(|&v| (v as f32).to_be_bytes()));
    let p = d.join("attached.img");
    write(&p, &file);
    check_raster(&read_dem(&p).unwrap(), -4.0, 3.0, 2.0, 2.0, 0.5, 1_737_400.0);
    // Detached, byte pointer, PC_REAL with line prefixes.
    let mut data = Vec::new();
    for row in raster().chunks(4) {
        data.extend_from_slice(&[0xAA; 3]);
        data.extend(row.iter().flat_map(|&v| (v as f32).to_le_bytes()));
    }
    let mut img = vec![0u8; 7];
    img.extend(data);
    write(&d.join("P.IMG"), &img);
    write(
        &d.join("P.LBL"),
        label(
            "(\"P.IMG\", 8 <BYTES>)",
            "PC_REAL",
            32,
            "0.002",
            "  LINE_PREFIX_BYTES = 3\r\n",
        )
        .as_bytes(),
    );
    check_raster(
        &read_dem(&d.join("P.LBL")).unwrap(),
        -4.0,
        3.0,
        2.0,
        2.0,
        0.5,
        1_737_400.0,
    );
    // LOLA polar float style: heights in kilometres.
    let km = label(
        "(\"P.IMG\", 8 <BYTES>)",
        "PC_REAL",
        32,
        "0.002",
        "  LINE_PREFIX_BYTES = 3\r\n",
    )
    .replace("UNIT = METER", "UNIT = KILOMETER")
    .replace("SCALING_FACTOR = 0.5", "SCALING_FACTOR = 0.0005")
    .replace("OFFSET = 1737400.", "OFFSET = 1737.4");
    write(&d.join("P.LBL"), km.as_bytes());
    check_raster(
        &read_dem(&d.join("P.LBL")).unwrap(),
        -4.0,
        3.0,
        2.0,
        2.0,
        0.5,
        1_737_400.0,
    );
    let bad_unit = km.replace("UNIT = KILOMETER", "UNIT = FEET");
    write(&d.join("P.LBL"), bad_unit.as_bytes());
    assert!(err(read_dem(&d.join("P.LBL"))).contains("UNIT = FEET"));
}

#[test]
fn pds3_errors_name_the_file_and_the_problem() {
    let d = dir("pds-bad");
    let img = img_i16_le();
    let put = |name: &str, lbl: String, data: &[u8]| {
        write(&d.join(format!("{name}.IMG")), data);
        write(&d.join(format!("{name}.LBL")), lbl.as_bytes());
        err(read_dem(&d.join(format!("{name}.LBL"))))
    };
    let ok = |name: &str| label(&format!("\"{name}.IMG\""), "LSB_INTEGER", 16, "0.005 <KM/PIXEL>", "");
    let e = put("T", ok("T"), &img[..img.len() - 1]);
    assert!(
        e.contains("T.IMG") && e.contains("truncated") && e.contains("24 bytes") && e.contains("has 23"),
        "{e}"
    );
    let e = put("B", label("\"B.IMG\"", "LSB_INTEGER", 12, "0.005", ""), &img);
    assert!(e.contains("SAMPLE_BITS = 12"), "{e}");
    let e = put("S", label("\"S.IMG\"", "VAX_REAL", 32, "0.005", ""), &img);
    assert!(e.contains("SAMPLE_TYPE = VAX_REAL"), "{e}");
    let e = put("L", ok("L").replace("  LINES = 3\r\n", ""), &img);
    assert!(e.contains("L.LBL") && e.contains("IMAGE object keyword LINES"), "{e}");
    let e = put(
        "M",
        ok("M").replace("MAP_SCALE = 0.005 <KM/PIXEL>", "MAP_SCALE = 5 <FURLONGS>"),
        &img,
    );
    assert!(e.contains("FURLONGS"), "{e}");
    let e = put("N", ok("N").replace("LINE_SAMPLES = 4", "LINE_SAMPLES = four"), &img);
    assert!(e.contains("LINE_SAMPLES = `four`"), "{e}");
    // A label cut inside a quoted value.
    let cut = ok("Q");
    let e = put("Q", cut[..cut.find("two lines").unwrap()].to_string(), &img);
    assert!(
        e.contains("Q.LBL") && e.contains("DESCRIPTION") && e.contains("not closed"),
        "{e}"
    );
    assert!(e.contains("Q.LBL"), "{e}");
    // Missing constant: LOLA's 16#8000# style for integers.
    let mut holes = img.clone();
    holes[10..12].copy_from_slice(&i16::MIN.to_le_bytes());
    let e = put(
        "H",
        label(
            "\"H.IMG\"",
            "LSB_INTEGER",
            16,
            "0.005",
            "  MISSING_CONSTANT = 16#8000#\r\n",
        ),
        &holes,
    );
    assert!(
        e.contains("1 of 12 pixels have no data") && e.contains("row 1, column 1"),
        "{e}"
    );
    let e = err(read_dem(&d.join("absent.img")));
    assert!(e.contains("absent.img"), "{e}");
    write(&d.join("raw.img"), &img);
    assert!(err(read_dem(&d.join("raw.img"))).contains("no detached label"));
    assert!(err(read_dem(Path::new("dem.xyz"))).contains("unknown DEM format"));
}

// ---------------------------------------------------------------- no panic on any input

mod no_panic {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn esri_ascii_on_mangled_text(cut in 0usize..120, junk in "[ -~\\n]{0,40}", at in 0usize..120) {
            let good = format!("{ASC_HEADER}{ASC_BODY}");
            let mut text: String = good.chars().take(cut.min(good.len())).collect();
            let at = at.min(text.len());
            text.insert_str(at, &junk);
            let _ = parse_esri_ascii(&text, Path::new("fuzz.asc"));
        }

        #[test]
        fn geotiff_on_mangled_bytes(cut in 0usize..400, flips in prop::collection::vec((0usize..400, any::<u8>()), 0..6)) {
            let mut bytes = geotiff(false, None, None, true);
            for (k, b) in flips {
                let n = bytes.len();
                bytes[k % n] = b;
            }
            bytes.truncate(cut.min(bytes.len()));
            let _ = decode_geotiff(&bytes, Path::new("fuzz.tif"));
        }

        #[test]
        fn pds3_on_mangled_labels(cut in 0usize..900, junk in "[ -~\\n]{0,30}", at in 0usize..900) {
            let d = dir("pds-fuzz");
            let good = label("\"F.IMG\"", "LSB_INTEGER", 16, "0.005 <KM/PIXEL>", "");
            let mut text: String = good.chars().take(cut.min(good.len())).collect();
            let at = at.min(text.len());
            text.insert_str(at, &junk);
            write(&d.join("F.IMG"), &img_i16_le());
            write(&d.join("F.LBL"), text.as_bytes());
            let _ = read_dem(&d.join("F.LBL"));
        }
    }
}

#[test]
fn relief_map_of_a_cratered_dem_renders() {
    use rover_physics::terrain::{self, CraterField, GridSpec};
    let grid = GridSpec::covering(0.0, 0.0, 20.0, 10.0, 0.1).unwrap();
    let mut map = terrain::flat(grid, 0.0).unwrap();
    let craters = CraterField::lunar(0.5, 0.5, 4.0, 9).unwrap().sample(&grid).unwrap();
    terrain::add_craters(&mut map, &craters);
    let mut plot = relief_map(&map, "Crater field");
    assert_eq!((plot.x.len(), plot.y.len(), plot.z.len()), (201, 101, 101));
    assert_eq!(plot.z[100][200], map.node_m(200, 100).unwrap());
    plot.paths.push(crate::plot::Series::new(
        "path",
        vec![(1.0, 5.0), (19.0, 5.0)],
        crate::plot::Style::Line,
    ));
    let svg = plot.to_svg().unwrap();
    assert!(svg.contains("Crater field"));
}

/// Issue A: a based integer whose radix is outside 2–36 (`LINES = 40#2#`) made
/// `u64::from_str_radix` panic; it is now a number that does not parse, named in the error.
#[test]
fn regression_a_pds3_based_integer_radix_outside_2_to_36() {
    for bad_radix in ["40#2#", "0#1#", "1#1#", "37#Z#", "99999999999#1#", "#1#", "16##"] {
        let extra = format!("\x20 MISSING_CONSTANT = {bad_radix}\r\n");
        let mut text = label("\"X.IMG\"", "LSB_INTEGER", 16, "0.005 <KM/PIXEL>", &extra)
            .replace("LINES = 3", &format!("LINES = {bad_radix}"));
        text.push_str("\r\n");
        let e = err(decode_pds3(text.as_bytes(), Path::new("based.img")));
        assert!(e.contains("LINES") && e.contains("not a number"), "{e}");
    }
    // A pointer whose record count times RECORD_BYTES overflows is an error too.
    let text = label("18446744073709551615", "LSB_INTEGER", 16, "0.005 <KM/PIXEL>", "")
        .replace("RECORD_BYTES = 8", "RECORD_BYTES = 1000000000");
    let e = err(decode_pds3(text.as_bytes(), Path::new("ptr.img")));
    assert!(e.contains("^IMAGE") || e.contains("truncated"), "{e}");
}

/// Issue F: an ASCII tag claiming more bytes than the decoder's limit made the tiff crate
/// print a `dbg!` line before our error (two lines on standard error). The structure is now
/// checked first, and the error names the tag.
#[test]
fn regression_f_an_oversized_ascii_tag_is_refused_before_the_decoder() {
    let mut bytes = geotiff(false, None, Some("-9999"), true);
    assert_eq!(&bytes[..4], b"II*\0");
    let ifd = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) as usize;
    let n = u16::from_le_bytes(bytes[ifd..ifd + 2].try_into().unwrap()) as usize;
    let entry = (0..n)
        .map(|k| ifd + 2 + 12 * k)
        .find(|&e| u16::from_le_bytes(bytes[e..e + 2].try_into().unwrap()) == 42113)
        .expect("the GDAL_NODATA entry");
    bytes[entry + 4..entry + 8].copy_from_slice(&0x4000_0000u32.to_le_bytes());
    let e = err(decode_geotiff(&bytes, Path::new("big-ascii.tif")));
    assert!(e.contains("tag 42113") && e.contains("big-ascii.tif"), "{e}");
    // A directory chain that loops is refused too.
    let mut looped = geotiff(false, None, None, true);
    let ifd = u32::from_le_bytes(looped[4..8].try_into().unwrap()) as usize;
    let n = u16::from_le_bytes(looped[ifd..ifd + 2].try_into().unwrap()) as usize;
    let next = ifd + 2 + 12 * n;
    looped[next..next + 4].copy_from_slice(&(ifd as u32).to_le_bytes());
    let e = err(decode_geotiff(&looped, Path::new("loop.tif")));
    assert!(e.contains("loops"), "{e}");
}
