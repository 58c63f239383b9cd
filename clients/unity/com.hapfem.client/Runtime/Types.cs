// The C API's value types, laid out as hapfem_client.h lays them out (blittable: sequential,
// only numbers). Frames and units are the server's: SI, right-handed, z up, quaternions
// (w, x, y, z) body to world; Conventions converts Unity's.
using System.Runtime.InteropServices;

namespace Hapfem
{
    /// <summary>A vector in the server's frame (m, m/s or N, as the field says).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Vec3
    {
        public double X, Y, Z;
        public Vec3(double x, double y, double z) { X = x; Y = y; Z = z; }
        public double Length { get { return System.Math.Sqrt(X * X + Y * Y + Z * Z); } }
        public override string ToString() { return "(" + X + ", " + Y + ", " + Z + ")"; }
    }

    /// <summary>A unit quaternion (w, x, y, z), the server's order.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Quat
    {
        public double W, X, Y, Z;
        public Quat(double w, double x, double y, double z) { W = w; X = x; Y = y; Z = z; }
        public static Quat Identity { get { return new Quat(1, 0, 0, 0); } }
    }

    /// <summary>A quaternion in Unity's order (x, y, z, w).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct QuatXyzw
    {
        public double X, Y, Z, W;
        public QuatXyzw(double x, double y, double z, double w) { X = x; Y = y; Z = z; W = w; }
    }

    /// <summary>3x3 matrix, row-major (stiffness, N/m).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Mat3
    {
        public double M00, M01, M02, M10, M11, M12, M20, M21, M22;
    }

    public enum Role { Haptic = 0, Viewer = 1, Observer = 2, LoadTest = 3 }
    public enum SessionState { Connecting = 0, Connected = 1, Closed = 2 }
    public enum Command { Reset = 0, Pause = 1, Resume = 2, StartRecording = 3, StopRecording = 4, LoadScene = 5 }
    public enum EventKind { State = 0, ContactModel = 1, Frame = 2, Stats = 3, Mesh = 4, CommandResult = 5 }

    /// <summary>Status codes (HAPFEM_OK, HAPFEM_E_*).</summary>
    public enum Result
    {
        Ok = 0, Argument = -1, Resolve = -2, Rejected = -3, NoAnswer = -4, Closed = -5,
        NoneYet = -6, TooSmall = -7, Internal = -8
    }

    /// <summary>hapfem_contact_model: the newest force and its local model.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ContactModel
    {
        public Vec3 ForceN;          // on the device, at the pose it was computed at
        public Vec3 TorqueNM;
        public Mat3 StiffnessNPerM;  // dF/dx
        public Vec3 PosePositionM;   // the probe position it was computed at
        public Quat PoseOrientation;
        public double ValidityRadiusM;
        public long ReceivedNs;      // Session.NowNs() clock
        public long ExpiresNs;
        public uint PoseSequence;    // the pose it answers (SendPose's sequence)
        public uint Flags;           // ContactFlags
        public ulong SimTick;
        public int ContactCount;
    }

    [System.Flags]
    public enum ContactFlags : uint
    {
        InContact = 1, Clamped = 2, RampingDown = 4, Paused = 8, ResetHappened = 16, Arming = 32
    }

    /// <summary>hapfem_status.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Status
    {
        public int Connected;
        public double TickRateHz, RttMs, ClockOffsetMs;
        public uint VertexCount, TriangleCount;
        public ulong DatagramsSent, DatagramsReceived, ContactModels, FramesCompleted;
        public ulong ContactModelsLost, EventsDropped;
    }

    public enum ToolShape { Sphere = 0, Capsule = 1 }

    /// <summary>hapfem_world: the server's tool (a pose is the pose of its reference point) and
    /// the world's gravity and up direction, in hapfem's frame (Conventions converts).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct World
    {
        public ToolShape ToolShape;
        public double ToolRadiusM, ToolLengthM;
        public Vec3 GravityMPerS2, Up;
    }

    /// <summary>hapfem_stats: the server's statistics.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Stats
    {
        public ulong SimTick;
        public double StepMsMedian, StepMsP99, StepMsMax;
        public ulong TicksRun, TicksMissed, Resets;
        public uint Sessions;
        public ulong DatagramsReceived, DatagramsSent, DatagramsDropped;
    }

    /// <summary>hapfem_event: Kind says which fields are filled.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Event
    {
        public EventKind Kind;
        public SessionState State;  // State
        public Result Status;       // State (closed: why), CommandResult
        public uint FrameId;        // Frame
        public uint CommandId;      // CommandResult
        public long TimeNs;         // when the library queued it
        public ulong SimTick;       // Frame, Stats, ContactModel
        public ContactModel ContactModel;
        public Stats Stats;
    }
}
