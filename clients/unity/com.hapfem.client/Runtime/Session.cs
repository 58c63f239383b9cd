// One session with hapfemd over the C API (docs/CLIENTS.md, "C#"). A SessionHandle owns the
// native session and closes it when disposed or finalised. Threads as in hapfem_client.h:
// any method from any thread, at once from several, except Dispose (races nothing on this
// session) and TryNextEvent (one reader at a time). The per-tick methods (SendPose,
// TryGetContactModel, TryNextEvent, TryGetFrame) allocate nothing and throw nothing.
using System;
using System.Runtime.InteropServices;

namespace Hapfem
{
    /// <summary>Owns a native hapfem_session; hapfem_close on release.</summary>
    public sealed class SessionHandle : SafeHandle
    {
        public SessionHandle() : base(IntPtr.Zero, true) { }
        internal SessionHandle(IntPtr session) : base(IntPtr.Zero, true) { SetHandle(session); }
        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }
        protected override bool ReleaseHandle()
        {
            NativeMethods.hapfem_close(handle);
            return true;
        }
    }

    /// <summary>A failed connect or command: the status code and the library's text.</summary>
    public sealed class HapfemException : Exception
    {
        public Result Result { get; private set; }
        public HapfemException(Result result, string message) : base(message) { Result = result; }
    }

    /// <summary>What to connect to and as what (hapfem_config), with the library's defaults
    /// (hapfem_config_default: 127.0.0.1:47600, haptic, the Touch's limits, every event).</summary>
    public sealed class SessionConfig
    {
        public string Host;
        public ushort Port;
        public Role Role;
        public string ClientName = "hapfem-csharp";
        // The device's limits (haptic sessions); the server clamps to them.
        public double MaxForceN, MaxStiffnessNPerM, MaxDampingNSPerM;
        // Requested stream rates, Hz (0: not wanted).
        public double ProxyStatesHz, VertexFramesHz, StatsHz;
        public bool FetchMesh;
        // Which events to queue: bits 1 << EventKind.
        public uint EventMask;

        public SessionConfig()
        {
            NativeConfig c;
            NativeMethods.hapfem_config_default(out c);
            Host = Marshal.PtrToStringAnsi(c.Host);
            Port = c.Port;
            Role = (Role)c.Role;
            MaxForceN = c.MaxForceN;
            MaxStiffnessNPerM = c.MaxStiffnessNPerM;
            MaxDampingNSPerM = c.MaxDampingNSPerM;
            ProxyStatesHz = c.ProxyStatesHz;
            VertexFramesHz = c.VertexFramesHz;
            StatsHz = c.StatsHz;
            FetchMesh = c.FetchMesh != 0;
            EventMask = c.EventMask;
        }
    }

    public sealed class Session : IDisposable
    {
        readonly SessionHandle handle_;
        static readonly Quat Identity = Quat.Identity;

        Session(IntPtr session) { handle_ = new SessionHandle(session); }

        /// <summary>The library's version text, e.g. "0.1.0 (protocol 1)".</summary>
        public static string LibraryVersion
        {
            get { return Marshal.PtrToStringAnsi(NativeMethods.hapfem_version()); }
        }

        /// <summary>The library's clock, ns: the one ReceivedNs, ExpiresNs and TimeNs are in.</summary>
        public static long NowNs() { return NativeMethods.hapfem_now_ns(); }

        /// <summary>Starts connecting and returns at once (State says how it goes).</summary>
        /// <exception cref="HapfemException">a wrong library version, a bad config or host</exception>
        public static Session Connect(SessionConfig config)
        {
            return Make(config, (ref NativeConfig c, out IntPtr s) => NativeMethods.hapfem_connect(ref c, out s));
        }

        /// <summary>Connects, waiting up to timeoutMs for the server's welcome (not on a game's
        /// main thread).</summary>
        /// <exception cref="HapfemException">refused, unanswered, or as for Connect</exception>
        public static Session Open(SessionConfig config, int timeoutMs)
        {
            return Make(config, (ref NativeConfig c, out IntPtr s) => NativeMethods.hapfem_open(ref c, timeoutMs, out s));
        }

        delegate int Starter(ref NativeConfig config, out IntPtr session);

        static Session Make(SessionConfig config, Starter start)
        {
            uint abi = NativeMethods.hapfem_abi_version();
            if (abi != NativeMethods.AbiVersion)
                throw new HapfemException(Result.Argument, "libhapfem_client has ABI " + abi +
                                          ", this binding needs " + NativeMethods.AbiVersion);
            NativeConfig c;
            NativeMethods.hapfem_config_default(out c);
            c.Port = config.Port;
            c.Role = (int)config.Role;
            c.MaxForceN = config.MaxForceN;
            c.MaxStiffnessNPerM = config.MaxStiffnessNPerM;
            c.MaxDampingNSPerM = config.MaxDampingNSPerM;
            c.ProxyStatesHz = config.ProxyStatesHz;
            c.VertexFramesHz = config.VertexFramesHz;
            c.StatsHz = config.StatsHz;
            c.FetchMesh = config.FetchMesh ? 1 : 0;
            c.EventMask = config.EventMask;
            // The library copies both strings during the call.
            IntPtr host = Marshal.StringToHGlobalAnsi(config.Host);
            IntPtr name = Marshal.StringToHGlobalAnsi(config.ClientName);
            try
            {
                c.Host = host;
                c.ClientName = name;
                IntPtr session;
                int result = start(ref c, out session);
                if (result != 0) throw new HapfemException((Result)result, NativeMethods.LastError());
                return new Session(session);
            }
            finally
            {
                Marshal.FreeHGlobal(host);
                Marshal.FreeHGlobal(name);
            }
        }

        /// <summary>Says goodbye and frees the native session (waits up to 50 ms).</summary>
        public void Dispose() { handle_.Dispose(); }

        /// <summary>Connecting, connected or closed; CloseReason says why it closed.</summary>
        public SessionState State
        {
            get
            {
                int state;
                NativeMethods.hapfem_get_state(handle_, out state);
                return (SessionState)state;
            }
        }

        /// <summary>Ok while connecting or connected; once closed, why (LastError has the text).</summary>
        public Result CloseReason
        {
            get
            {
                int state;
                return (Result)NativeMethods.hapfem_get_state(handle_, out state);
            }
        }

        /// <summary>What the last failing call on this thread said.</summary>
        public static string LastError { get { return NativeMethods.LastError(); } }

        /// <summary>Sends the probe's pose, m and (w, x, y, z); returns false if the session is
        /// closed. sequence: what the contact models computed at this pose echo.</summary>
        public bool SendPose(Vec3 positionM, Quat orientation, Vec3 velocityMPerS, out uint sequence)
        {
            return NativeMethods.hapfem_send_pose(handle_, ref positionM, ref orientation,
                                                  ref velocityMPerS, out sequence) == 0;
        }

        public bool SendPose(Vec3 positionM)
        {
            uint sequence;
            Quat q = Identity;
            Vec3 still = new Vec3();
            return NativeMethods.hapfem_send_pose(handle_, ref positionM, ref q, ref still, out sequence) == 0;
        }

        /// <summary>The newest contact model; false before the first.</summary>
        public bool TryGetContactModel(out ContactModel model)
        {
            return NativeMethods.hapfem_get_contact_model(handle_, out model) == 0;
        }

        /// <summary>The oldest queued event, removed from the queue; false when empty.</summary>
        public bool TryNextEvent(out Event e) { return NativeMethods.hapfem_next_event(handle_, out e) == 0; }

        public Status Status
        {
            get
            {
                Status s;
                NativeMethods.hapfem_get_status(handle_, out s);
                return s;
            }
        }

        /// <summary>The tool and world of the server's welcome; false before it, or from an
        /// older server that does not say.</summary>
        public bool TryGetWorld(out World world) { return NativeMethods.hapfem_get_world(handle_, out world) == 0; }

        public bool TryGetStats(out Stats stats) { return NativeMethods.hapfem_get_stats(handle_, out stats) == 0; }

        /// <summary>The surface mesh (FetchMesh): rest positions (3 floats a vertex, m) and
        /// triangles (3 indices each, counter-clockwise from outside); false before it came.</summary>
        public bool TryGetMesh(out float[] positionsM, out uint[] triangles)
        {
            positionsM = null;
            triangles = null;
            UIntPtr vertices, faces;
            int result = NativeMethods.hapfem_get_mesh(handle_, null, UIntPtr.Zero, null, UIntPtr.Zero,
                                                       out vertices, out faces);
            if (result != (int)Result.TooSmall && result != 0) return false;
            positionsM = new float[3 * (long)vertices.ToUInt64()];
            triangles = new uint[3 * (long)faces.ToUInt64()];
            return NativeMethods.hapfem_get_mesh(handle_, positionsM, vertices, triangles, faces,
                                                 out vertices, out faces) == 0;
        }

        /// <summary>Copies the newest complete vertex frame into positionsM (3 floats a vertex,
        /// sized from TryGetMesh); false before the first or if it does not fit.</summary>
        public bool TryGetFrame(float[] positionsM, out uint frameId)
        {
            return NativeMethods.hapfem_get_frame(handle_, positionsM, (UIntPtr)(positionsM.Length / 3),
                                                  out frameId) == 0;
        }

        /// <summary>Sends a command and returns at once; the result comes as a CommandResult
        /// event with this id. 0 if it could not be sent.</summary>
        public uint SendCommand(Command kind, string argument)
        {
            uint id;
            return NativeMethods.hapfem_send_command(handle_, (int)kind, argument, out id) == 0 ? id : 0;
        }

        /// <summary>Sends a command and waits up to timeoutMs for its result (not on a game's
        /// main thread).</summary>
        public Result RunCommand(Command kind, string argument, int timeoutMs)
        {
            return (Result)NativeMethods.hapfem_command(handle_, (int)kind, argument, timeoutMs);
        }
    }
}
