#!/usr/bin/python3
"""Writes the organ scene's surfaces (configs/organ/): a smooth liver-like lobe, a tumour inside
it, and a finer visual surface of the lobe with normals and UVs. No data is downloaded: each is
an icosphere pushed out along its rays by a smooth function, so it stays closed, manifold and free
of self-intersections (a star-shaped surface). scripts/make-organ.sh meshes them.

Usage: scripts/make-organ.py OUTPUT_DIR
       scripts/make-organ.py --visual-vertices N FILE.obj   (a visual surface of about N vertices,
                                                            latitude-longitude: for benchmarks)
"""
import math
import sys

# Lobe: an ellipsoid (semi-axes, m) with two smooth bulges, centred on the origin.
SEMI_AXES_M = (0.09, 0.06, 0.035)
TUMOUR_CENTRE_M = (0.03, 0.01, 0.0)
TUMOUR_RADIUS_M = 0.018


def icosphere(subdivisions):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    v = [normalized(p) for p in v]
    for _ in range(subdivisions):
        middle, finer = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in middle:
                middle[key] = len(v)
                v.append(normalized([(v[a][i] + v[b][i]) / 2 for i in range(3)]))
            return middle[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            finer += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = finer
    return v, f


def normalized(p):
    n = math.sqrt(sum(x * x for x in p))
    return tuple(x / n for x in p)


def lobe_radius(d):
    """Distance from the centre to the lobe's surface along unit direction d, m."""
    x, y, z = d
    ellipsoid = 1 / math.sqrt((x / SEMI_AXES_M[0]) ** 2 + (y / SEMI_AXES_M[1]) ** 2 +
                              (z / SEMI_AXES_M[2]) ** 2)
    # A bulge toward +x+y and a shallow notch toward -x: smooth, and positive everywhere.
    return ellipsoid * (1 + 0.15 * max(0.0, x + y) ** 2 - 0.08 * max(0.0, -x) ** 3)


def lobe(subdivisions):
    directions, faces = icosphere(subdivisions)
    return [tuple(lobe_radius(d) * c for c in d) for d in directions], faces, directions


def write_obj(path, vertices, faces, normals=None, uvs=None, comment=""):
    with open(path, "w") as out:
        out.write(f"# {comment} (scripts/make-organ.py), metres\n")
        for p in vertices:
            out.write("v %.7f %.7f %.7f\n" % p)
        if normals:
            for n in normals:
                out.write("vn %.6f %.6f %.6f\n" % n)
        if uvs:
            for uv in uvs:
                out.write("vt %.6f %.6f\n" % uv)
        for a, b, c in faces:
            if normals and uvs:
                out.write("f %d/%d/%d %d/%d/%d %d/%d/%d\n" %
                          (a + 1, a + 1, a + 1, b + 1, b + 1, b + 1, c + 1, c + 1, c + 1))
            else:
                out.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))


def vertex_normals(vertices, faces):
    n = [[0.0, 0.0, 0.0] for _ in vertices]
    for a, b, c in faces:
        u = [vertices[b][i] - vertices[a][i] for i in range(3)]
        w = [vertices[c][i] - vertices[a][i] for i in range(3)]
        cross = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
        for v in (a, b, c):
            for i in range(3):
                n[v][i] += cross[i]
    return [normalized(x) for x in n]


def lat_long_lobe(vertex_count):
    """The lobe as a latitude-longitude grid of about vertex_count vertices (2 s^2 for s
    stacks), with normals and UVs; the poles are fans."""
    stacks = max(3, round(math.sqrt(vertex_count / 2)))
    slices = 2 * stacks
    directions, uvs = [(0.0, 0.0, 1.0)], [(0.5, 1.0)]
    for i in range(1, stacks):
        theta = math.pi * i / stacks
        for j in range(slices):
            phi = 2 * math.pi * j / slices
            directions.append((math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi),
                               math.cos(theta)))
            uvs.append((j / slices, 1 - i / stacks))
    directions.append((0.0, 0.0, -1.0))
    uvs.append((0.5, 0.0))
    ring = lambda i, j: 1 + (i - 1) * slices + j % slices  # noqa: E731
    faces = [(0, ring(1, j), ring(1, j + 1)) for j in range(slices)]
    for i in range(1, stacks - 1):
        for j in range(slices):
            faces += [(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)),
                      (ring(i, j), ring(i + 1, j + 1), ring(i, j + 1))]
    south = len(directions) - 1
    faces += [(south, ring(stacks - 1, j + 1), ring(stacks - 1, j)) for j in range(slices)]
    vertices = [tuple(lobe_radius(d) * c for c in d) for d in directions]
    return vertices, faces, uvs


def main():
    if sys.argv[1] == "--visual-vertices":
        vertices, faces, uvs = lat_long_lobe(int(sys.argv[2]))
        write_obj(sys.argv[3], vertices, faces, vertex_normals(vertices, faces), uvs,
                  comment=f"organ lobe, {len(vertices)}-vertex visual surface")
        return
    out = sys.argv[1]
    vertices, faces, _ = lobe(3)  # 1,280 triangles: what the FEM is meshed from
    write_obj(f"{out}/organ.obj", vertices, faces, comment="organ lobe, FEM surface")
    directions, tumour_faces = icosphere(2)
    tumour = [tuple(TUMOUR_CENTRE_M[i] + TUMOUR_RADIUS_M * d[i] for i in range(3))
              for d in directions]
    write_obj(f"{out}/tumour.obj", tumour, tumour_faces, comment="tumour inside the lobe")
    vertices, faces, directions = lobe(4)  # 5,120 triangles: what a headset shows
    uvs = [(0.5 + math.atan2(d[1], d[0]) / (2 * math.pi), 0.5 + math.asin(d[2]) / math.pi)
           for d in directions]
    write_obj(f"{out}/organ_visual.obj", vertices, faces, vertex_normals(vertices, faces), uvs,
              comment="organ lobe, visual surface with normals and UVs")


if __name__ == "__main__":
    main()
