//! Mesh readers: the same sphere written to every format reads back to the same added-mass
//! matrix; malformed, truncated and bad meshes are reported with their location.

use paramass_bem::mesh::generate::{icosphere, sphere_latlong};
use paramass_bem::mesh::io::*;
use paramass_bem::{solve_closed, BemError, Mesh, MeshError, Options};

/// The plain constant-panel matrix: the same panels read from another file give it to
/// round-off. (The corrected matrix also depends on where each panel's vertex list starts,
/// through the subdivision of the corrections' quadrature: about 1e-5 relative.)
fn solve(m: &Mesh) -> paramass_bem::AddedMass {
    let o = Options {
        corrections: false,
        ..Options::default()
    };
    solve_closed(m, &o).unwrap().added_mass
}

fn rel_diff(a: &paramass_bem::AddedMass, b: &paramass_bem::AddedMass) -> f64 {
    let s = a.m.iter().flatten().fold(0.0_f64, |x, v| x.max(v.abs()));
    a.max_abs_diff(b) / s
}

#[test]
fn same_sphere_from_every_format_gives_the_same_matrix() {
    let mesh = icosphere(0.8, 4).unwrap();
    let reference = solve(&mesh);
    let cases: Vec<(Format, Vec<u8>, f64)> = vec![
        (Format::Stl, write_stl_ascii(&mesh).into_bytes(), 1e-10),
        (Format::Stl, write_stl_binary(&mesh), 1e-5), // single precision
        (Format::Obj, write_obj(&mesh).into_bytes(), 1e-10),
        (Format::Msh, write_msh(&mesh).into_bytes(), 1e-10),
        (Format::Gdf, write_gdf(&mesh).into_bytes(), 1e-10),
        (Format::NemohDat, write_nemoh(&mesh).into_bytes(), 1e-10),
    ];
    for (fmt, bytes, tol) in cases {
        let m = parse_mesh(&bytes, fmt, "test").unwrap();
        assert_eq!(m.len(), mesh.len(), "{fmt:?}");
        assert_eq!(
            m.vertices.len(),
            mesh.vertices.len(),
            "{fmt:?}: vertices merged"
        );
        let d = rel_diff(&reference, &solve(&m));
        assert!(d < tol, "{fmt:?}: {d}");
    }
}

#[test]
fn quads_and_pole_triangles_survive_gdf_nemoh_obj_msh() {
    let mesh = sphere_latlong(1.0, 8, 12).unwrap();
    let reference = solve(&mesh);
    for (fmt, text) in [
        (Format::Gdf, write_gdf(&mesh)),
        (Format::NemohDat, write_nemoh(&mesh)),
        (Format::Obj, write_obj(&mesh)),
        (Format::Msh, write_msh(&mesh)),
    ] {
        let m = parse_mesh(text.as_bytes(), fmt, "t").unwrap();
        assert_eq!(
            m.panels.iter().filter(|p| p.n_nodes == 3).count(),
            24,
            "{fmt:?}"
        );
        assert!(rel_diff(&reference, &solve(&m)) < 1e-10, "{fmt:?}");
    }
}

#[test]
fn files_on_disk_and_gdf_symmetry() {
    let dir = std::env::temp_dir().join(format!("paramass-bem-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = icosphere(1.0, 3).unwrap();
    let p = dir.join("s.obj");
    std::fs::write(&p, write_obj(&mesh)).unwrap();
    assert_eq!(read_mesh(&p).unwrap().len(), mesh.len());
    let bad = dir.join("s.xyz");
    std::fs::write(&bad, "x").unwrap();
    assert!(matches!(
        read_mesh(&bad),
        Err(ReadError::UnknownFormat { .. })
    ));
    assert!(matches!(
        read_mesh(&dir.join("missing.stl")),
        Err(ReadError::Io { .. })
    ));
    // A half sphere (x >= 0) with ISX = 1 is the whole sphere.
    let full = sphere_latlong(1.0, 8, 16).unwrap();
    let lat = paramass_bem::mesh::generate::ellipsoid_latlong(
        glam::DVec3::ONE,
        8,
        16,
        paramass_bem::mesh::generate::Axis::X,
    )
    .unwrap();
    let half: Vec<_> = lat.panels.iter().filter(|p| p.centroid.x > 0.0).collect();
    let mut s = format!("half sphere\n1.0 9.81\n1 0\n{}\n", half.len());
    for p in &half {
        let nodes = p.node_slice();
        for k in 0..4 {
            let v = lat.vertices[nodes[k.min(nodes.len() - 1)]];
            s.push_str(&format!("{} {} {}\n", v.x, v.y, v.z));
        }
    }
    let m = parse_mesh(s.as_bytes(), Format::Gdf, "half.gdf").unwrap();
    assert_eq!(m.len(), lat.len());
    m.validate_closed().unwrap();
    let d = rel_diff(&solve(&m), &solve(&lat));
    assert!(d < 1e-8, "{d}");
    assert_eq!(full.len(), lat.len());
    std::fs::remove_dir_all(&dir).ok();
}

fn parse_err(bytes: &[u8], fmt: Format) -> ReadError {
    parse_mesh(bytes, fmt, "bad").unwrap_err()
}

#[test]
fn malformed_and_truncated_files_name_the_line_or_byte() {
    let mesh = icosphere(1.0, 2).unwrap();
    // Truncated binary STL: byte offset of the first incomplete triangle.
    let b = write_stl_binary(&mesh);
    match parse_err(&b[..84 + 50 * 7 + 20], Format::Stl) {
        ReadError::Binary { offset, msg, .. } => {
            assert_eq!(offset, 84 + 50 * 7);
            assert!(msg.contains("truncated"));
        }
        e => panic!("{e}"),
    }
    match parse_err(&b[..40], Format::Stl) {
        ReadError::Binary { offset: 40, .. } => {}
        e => panic!("{e}"),
    }
    // ASCII STL with a bad number on line 4 and a truncated one.
    let s = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n";
    match parse_err(s.as_bytes(), Format::Stl) {
        ReadError::Parse { line: 4, .. } => {}
        e => panic!("{e}"),
    }
    let full = write_stl_ascii(&mesh);
    let cut: String = full.lines().take(10).collect::<Vec<_>>().join("\n");
    match parse_err(cut.as_bytes(), Format::Stl) {
        ReadError::Parse { msg, .. } => assert!(msg.contains("truncated"), "{msg}"),
        e => panic!("{e}"),
    }
    // OBJ: index out of range on line 3.
    match parse_err(b"v 0 0 0\nv 1 0 0\nf 1 2 3\n", Format::Obj) {
        ReadError::Parse { line: 3, .. } => {}
        e => panic!("{e}"),
    }
    // MSH: truncated elements; binary refused.
    let msh = write_msh(&mesh);
    let n = msh.lines().count();
    let cut: String = msh.lines().take(n - 5).collect::<Vec<_>>().join("\n");
    match parse_err(cut.as_bytes(), Format::Msh) {
        ReadError::Parse { msg, .. } => assert!(msg.contains("end of file"), "{msg}"),
        e => panic!("{e}"),
    }
    match parse_err(b"$MeshFormat\n4.1 1 8\n", Format::Msh) {
        ReadError::Parse { line: 2, msg, .. } => assert!(msg.contains("binary")),
        e => panic!("{e}"),
    }
    // GDF: fewer panels than NPAN; a bad number on line 5.
    let gdf = write_gdf(&mesh);
    let cut: String = gdf.lines().take(30).collect::<Vec<_>>().join("\n");
    match parse_err(cut.as_bytes(), Format::Gdf) {
        ReadError::Parse { msg, .. } => assert!(msg.contains("truncated")),
        e => panic!("{e}"),
    }
    match parse_err(b"h\n1 9.8\n0 0\n1\n0 0 x\n", Format::Gdf) {
        ReadError::Parse { line: 5, .. } => {}
        e => panic!("{e}"),
    }
    // Nemoh: missing terminator.
    let nem = write_nemoh(&mesh);
    let cut: String = nem
        .lines()
        .take(nem.lines().count() - 1)
        .collect::<Vec<_>>()
        .join("\n");
    match parse_err(cut.as_bytes(), Format::NemohDat) {
        ReadError::Parse { msg, .. } => assert!(msg.contains("truncated")),
        e => panic!("{e}"),
    }
    // Empty mesh.
    match parse_err(b"solid empty\nendsolid empty\n", Format::Stl) {
        ReadError::Mesh {
            source: MeshError::Empty,
            ..
        } => {}
        e => panic!("{e}"),
    }
    match parse_err(b"# nothing\n", Format::Obj) {
        ReadError::Mesh {
            source: MeshError::Empty,
            ..
        } => {}
        e => panic!("{e}"),
    }
}

#[test]
fn bad_meshes_are_refused_by_the_solver() {
    let mesh = icosphere(1.0, 3).unwrap();
    // Open: drop three panels.
    let faces: Vec<Vec<usize>> = mesh.panels[3..]
        .iter()
        .map(|p| p.node_slice().to_vec())
        .collect();
    let open = Mesh::new(mesh.vertices.clone(), &faces).unwrap();
    match solve_closed(&open, &Options::default()) {
        Err(BemError::Mesh(MeshError::Open { free_edges, .. })) => assert!(free_edges > 0),
        e => panic!("{e:?}"),
    }
    let msg = solve_closed(&open, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("open-shell") && msg.contains("free edge"),
        "{msg}"
    );
    // Inverted: every panel flipped; reorient fixes it and gives the same matrix.
    let mut inv = mesh.clone();
    for i in 0..inv.len() {
        inv.flip_panel(i);
    }
    assert!(matches!(
        solve_closed(&inv, &Options::default()),
        Err(BemError::Mesh(MeshError::Inverted { .. }))
    ));
    assert_eq!(inv.reorient(), mesh.len());
    assert!(rel_diff(&solve(&mesh), &solve(&inv)) < 1e-12);
    // Degenerate panel: collapse one vertex onto its neighbour's edge midpoint.
    let mut faces: Vec<Vec<usize>> = mesh
        .panels
        .iter()
        .map(|p| p.node_slice().to_vec())
        .collect();
    let mut v = mesh.vertices.clone();
    let f7 = faces[7].clone();
    v.push(0.5 * (v[f7[0]] + v[f7[1]]));
    faces.push(vec![f7[0], v.len() - 1, f7[1]]);
    let deg = Mesh::new(v, &faces).unwrap();
    match solve_closed(&deg, &Options::default()) {
        Err(BemError::Mesh(MeshError::Degenerate { panel, .. })) => assert_eq!(panel, mesh.len()),
        e => panic!("{e:?}"),
    }
    // Memory refusal with an injected limit.
    let o = Options {
        memory_limit: Some(1000),
        ..Default::default()
    };
    assert!(matches!(
        solve_closed(&mesh, &o),
        Err(BemError::Solve(
            paramass_bem::solve::SolveError::OutOfMemory { .. }
        ))
    ));
    // Bad density.
    let o = Options {
        rho: -1.0,
        ..Default::default()
    };
    assert!(matches!(solve_closed(&mesh, &o), Err(BemError::Invalid(_))));
}

#[test]
fn format_variants_obj_slashes_msh_extra_elements_nemoh_symmetry() {
    // OBJ with v/vt/vn references, negative indices and comments: a tetrahedron.
    let obj = "# tet\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1/1/1 3//1 2\nf 1 2 4\nf -3 -2 -1\nf 1 4 3\n";
    let m = parse_mesh(obj.as_bytes(), Format::Obj, "t.obj").unwrap();
    m.validate_closed().unwrap();
    assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-15);
    // MSH with point and line elements besides the triangles.
    let msh = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n1 0 0 0 1 1 1 0 0\n$EndEntities\n\
$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n\
$Elements\n3 6 1 6\n0 1 15 1\n1 1\n1 1 1 1\n2 1 2\n2 1 2 4\n3 1 3 2\n4 1 2 4\n5 1 4 3\n6 2 3 4\n$EndElements\n";
    let m = parse_mesh(msh.as_bytes(), Format::Msh, "t.msh").unwrap();
    assert_eq!(m.len(), 4);
    m.validate_closed().unwrap();
    // Nemoh with ISYM = 1: the half y >= 0 of a lat-long sphere about y.
    let lat = paramass_bem::mesh::generate::ellipsoid_latlong(
        glam::DVec3::ONE,
        8,
        16,
        paramass_bem::mesh::generate::Axis::Y,
    )
    .unwrap();
    let keep: Vec<_> = lat.panels.iter().filter(|p| p.centroid.y > 0.0).collect();
    let mut s = String::from("2 1\n");
    for (i, v) in lat.vertices.iter().enumerate() {
        s.push_str(&format!("{} {} {} {}\n", i + 1, v.x, v.y, v.z));
    }
    s.push_str("0 0. 0. 0.\n");
    for p in &keep {
        let n = p.node_slice();
        let ids: Vec<String> = (0..4)
            .map(|k| (n[k.min(n.len() - 1)] + 1).to_string())
            .collect();
        s.push_str(&ids.join(" "));
        s.push('\n');
    }
    s.push_str("0 0 0 0\n");
    let m = parse_mesh(s.as_bytes(), Format::NemohDat, "half.dat").unwrap();
    assert_eq!(m.len(), lat.len());
    m.validate_closed().unwrap();
    assert!(rel_diff(&solve(&m), &solve(&lat)) < 1e-8);
}

#[test]
fn ascii_stl_with_two_solids_reads_both() {
    let mesh = icosphere(1.0, 2).unwrap();
    let one = write_stl_ascii(&mesh);
    // Split the facets into two solids.
    let lines: Vec<&str> = one.lines().collect();
    let body = &lines[1..lines.len() - 1];
    let half = (body.len() / 7 / 2) * 7;
    let text = format!(
        "solid a\n{}\nendsolid a\nsolid b\n{}\nendsolid b\n",
        body[..half].join("\n"),
        body[half..].join("\n")
    );
    let m = parse_mesh(text.as_bytes(), Format::Stl, "two.stl").unwrap();
    assert_eq!(m.len(), mesh.len());
    m.validate_closed().unwrap();
}
