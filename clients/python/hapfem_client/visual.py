"""The deformed visual surface, rebuilt from vertex frames (docs/PROTOCOL.md section 6, "The
visual surface"), as the C++ library's clients/visual_surface.h does it: a visual vertex is the
weighted sum of four frame vertices, its tet's corners (layout BoundNodes), or a frame vertex
itself (VisualVertices). Its normal is its rest normal carried by the deformation: by the tet's
deformation gradient F as normals go, cof(F) n (BoundNodes), or turned by the shortest rotation
taking the surface's area-weighted normal there at rest to the deformed one (VisualVertices).

    visual = session.visual              # once the mesh has come (fetch_mesh=True)
    positions_m, normals = visual.deform(session.frame)
"""
import numpy as np

from . import wire


def _vertex_normals(positions, triangles, vertex_count):
    """Area-weighted, unit (zero where no triangle is)."""
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)
    summed = np.zeros((vertex_count, 3), dtype=np.float64)
    for k in range(3):
        np.add.at(summed, triangles[:, k], face)
    length = np.linalg.norm(summed, axis=1, keepdims=True)
    return np.divide(summed, length, out=np.zeros_like(summed), where=length > 0)


class VisualSurface:
    """From the parts of the mesh; raises ValueError when they disagree."""

    def __init__(self, layout, rest_positions, triangles, visual_triangles, binding_indices,
                 binding_weights, normals, tex_coords):
        self.bound = layout == wire.LAYOUT_BOUND_NODES
        frame_vertices = len(rest_positions)
        if self.bound:
            self.binding_indices = np.asarray(binding_indices, dtype=np.int64).reshape(-1, 4)
            self.binding_weights = np.asarray(binding_weights, dtype=np.float32).reshape(-1, 4)
            if self.binding_indices.shape != self.binding_weights.shape:
                raise ValueError("the binding's indices and weights differ in count")
            if self.binding_indices.size and self.binding_indices.max() >= frame_vertices:
                raise ValueError("the binding names a frame vertex past the frame")
            self.triangles = np.asarray(visual_triangles, dtype=np.int64).reshape(-1, 3)
            vertices = len(self.binding_indices)
        else:
            self.triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
            vertices = frame_vertices
        if self.triangles.size and self.triangles.max() >= vertices:
            raise ValueError("a visual triangle names a vertex past the visual surface")
        self.rest_normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        if len(self.rest_normals) != vertices:
            raise ValueError("the normals are not one per visual vertex")
        self.tex_coords = (np.asarray(tex_coords, dtype=np.float32).reshape(-1, 2)
                           if tex_coords is not None else None)
        if self.tex_coords is not None and len(self.tex_coords) != vertices:
            raise ValueError("the texture coordinates are not one per visual vertex")
        self.vertex_count = vertices
        frame = np.asarray(rest_positions, dtype=np.float32)
        self.rest_positions = self.positions(frame)
        if self.bound:
            self._rest_edges_inverse = np.linalg.inv(self._edges(frame))
        else:
            self._rest_face_normals = _vertex_normals(self.rest_positions.astype(np.float64),
                                                      self.triangles, vertices)

    def _edges(self, frame):
        """Each visual vertex's tet: its edges from the first corner, as columns (V, 3, 3)."""
        corners = frame[self.binding_indices].astype(np.float64)
        return np.transpose(corners[:, 1:] - corners[:, :1], (0, 2, 1))

    def positions(self, frame):
        """The visual vertices of a frame (float32 (frame vertices, 3)), m."""
        if not self.bound:
            return np.asarray(frame, dtype=np.float32)
        return np.einsum("vk,vkd->vd", self.binding_weights, frame[self.binding_indices])

    def deform(self, frame):
        """Positions (float32 (V, 3), m) and unit normals (float32 (V, 3)) at a frame."""
        x = self.positions(frame)
        n = self.rest_normals
        if self.bound:
            f = self._edges(np.asarray(frame, dtype=np.float32)) @ self._rest_edges_inverse
            # cof(F) n = det(F) F^-T n, column by column: how F carries normals.
            c = np.stack([np.cross(f[:, :, 1], f[:, :, 2]), np.cross(f[:, :, 2], f[:, :, 0]),
                          np.cross(f[:, :, 0], f[:, :, 1])], axis=2)
            turned = np.einsum("vij,vj->vi", c, n)
        else:
            a = self._rest_face_normals
            b = _vertex_normals(x.astype(np.float64), self.triangles, self.vertex_count)
            c = np.sum(a * b, axis=1, keepdims=True)
            axis = np.cross(a, b)
            # Rodrigues' formula for the rotation taking unit a to unit b, applied to n.
            safe = (c > -0.999) & (np.linalg.norm(a, axis=1, keepdims=True) > 0) & (
                np.linalg.norm(b, axis=1, keepdims=True) > 0)
            turned = n * c + np.cross(axis, n) + axis * (
                np.sum(axis * n, axis=1, keepdims=True) / np.where(safe, 1.0 + c, 1.0))
            turned = np.where(safe, turned, n)
        length = np.linalg.norm(turned, axis=1, keepdims=True)
        turned = np.where(length > 0, turned / np.where(length > 0, length, 1.0), n)
        return x.astype(np.float32), turned.astype(np.float32)
