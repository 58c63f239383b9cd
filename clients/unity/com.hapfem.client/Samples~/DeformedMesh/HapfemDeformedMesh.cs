// Builds a Mesh from the server's surface (fetched once) and moves its vertices to each new
// vertex frame, converted to Unity's frame. Needs a MeshFilter on the same GameObject. Allocates
// its buffers once, when the mesh arrives; nothing per frame.
using Hapfem;
using UnityEngine;

[RequireComponent(typeof(MeshFilter))]
public class HapfemDeformedMesh : MonoBehaviour
{
    public string host = "127.0.0.1";
    public int port = 47600;
    public float framesHz = 60f;

    Session session_;
    Mesh mesh_;
    float[] frame_;
    Vector3[] vertices_;
    uint shownFrame_;

    void OnEnable()
    {
        var config = new SessionConfig { Host = host, Port = (ushort)port, Role = Role.Viewer,
                                         ClientName = "unity-mesh", VertexFramesHz = framesHz,
                                         FetchMesh = true,
                                         EventMask = (1u << (int)EventKind.Mesh) | (1u << (int)EventKind.Frame) |
                                                     (1u << (int)EventKind.State) };
        session_ = Session.Connect(config);
    }

    void Update()
    {
        if (session_ == null) return;
        Event e;
        bool newFrame = false;
        while (session_.TryNextEvent(out e))
        {
            if (e.Kind == EventKind.Mesh) BuildMesh();
            if (e.Kind == EventKind.Frame) newFrame = true;
        }
        uint id;
        if (!newFrame || mesh_ == null || !session_.TryGetFrame(frame_, out id) || id == shownFrame_) return;
        shownFrame_ = id;
        ToUnity(frame_, vertices_);
        mesh_.vertices = vertices_;
        mesh_.RecalculateNormals();
        mesh_.RecalculateBounds();
    }

    void BuildMesh()
    {
        float[] rest;
        uint[] triangles;
        if (!session_.TryGetMesh(out rest, out triangles)) return;
        frame_ = new float[rest.Length];
        vertices_ = new Vector3[rest.Length / 3];
        ToUnity(rest, vertices_);
        // The server's triangles are counter-clockwise seen from outside; the axis swap is a
        // mirror, which makes them clockwise, Unity's front faces: the indices stay as they are.
        var indices = new int[triangles.Length];
        for (int i = 0; i < triangles.Length; ++i) indices[i] = (int)triangles[i];
        mesh_ = new Mesh();
        mesh_.MarkDynamic();
        mesh_.vertices = vertices_;
        mesh_.triangles = indices;
        mesh_.RecalculateNormals();
        GetComponent<MeshFilter>().mesh = mesh_;
    }

    static void ToUnity(float[] server, Vector3[] unity)
    {
        for (int v = 0; v < unity.Length; ++v)
        {
            Vec3 u = Conventions.ToUnity(new Vec3(server[3 * v], server[3 * v + 1], server[3 * v + 2]));
            unity[v] = new Vector3((float)u.X, (float)u.Y, (float)u.Z);
        }
    }

    void OnDisable()
    {
        if (session_ != null) session_.Dispose();
        session_ = null;
    }
}
