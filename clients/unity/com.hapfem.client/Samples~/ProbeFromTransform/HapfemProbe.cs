// Sends this GameObject's Transform as the haptic probe's pose every frame and keeps the newest
// contact force, in Unity's frame (Hapfem.Conventions). Connects without blocking the main
// thread. A force-feedback device would run its own servo loop on a thread of its own with a
// renderer; this component is for seeing and logging the force in a scene.
using Hapfem;
using UnityEngine;

public class HapfemProbe : MonoBehaviour
{
    public string host = "127.0.0.1";
    public int port = 47600;
    [Tooltip("Where the server's origin sits in this scene (its frame is z up, metres)")]
    public Transform serverOrigin;

    public Vector3 forceN;  // the newest contact force, Unity's frame
    public bool inContact;

    Session session_;

    void OnEnable()
    {
        var config = new SessionConfig { Host = host, Port = (ushort)port, Role = Role.Haptic,
                                         ClientName = "unity-probe",
                                         EventMask = 1u << (int)EventKind.State };
        session_ = Session.Connect(config);
    }

    void Update()
    {
        if (session_ == null) return;
        Event e;
        while (session_.TryNextEvent(out e))
        {
            if (e.Kind == EventKind.State && e.State == SessionState.Closed)
                Debug.LogWarning("hapfem: session closed: " + e.Status);
        }
        Vector3 p = serverOrigin != null ? serverOrigin.InverseTransformPoint(transform.position)
                                         : transform.position;
        Quaternion r = serverOrigin != null ? Quaternion.Inverse(serverOrigin.rotation) * transform.rotation
                                            : transform.rotation;
        Vec3 position = Conventions.FromUnity(new Vec3(p.x, p.y, p.z));
        Quat orientation = Conventions.FromUnity(new QuatXyzw(r.x, r.y, r.z, r.w));
        uint sequence;
        session_.SendPose(position, orientation, new Vec3(), out sequence);
        ContactModel model;
        if (session_.TryGetContactModel(out model))
        {
            Vec3 f = Conventions.ToUnity(model.ForceN);
            forceN = new Vector3((float)f.X, (float)f.Y, (float)f.Z);
            inContact = (model.Flags & (uint)ContactFlags.InContact) != 0;
        }
    }

    void OnDisable()
    {
        if (session_ != null) session_.Dispose();
        session_ = null;
    }
}
