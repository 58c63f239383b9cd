// The C API (hapfem/hapfem_client.h) as P/Invoke declarations. Every struct passed is
// blittable and every array a pinned blittable array, so no call marshals or allocates.
using System;
using System.Runtime.InteropServices;

namespace Hapfem
{
    internal static class NativeMethods
    {
        // libhapfem_client.so.1 on Linux, hapfem_client.dll on Windows, libhapfem_client.dylib.
        internal const string Library = "hapfem_client";

        // HAPFEM_ABI_VERSION of the header this binding follows; Session checks the library's.
        internal const uint AbiVersion = 1;

        [DllImport(Library)] internal static extern uint hapfem_abi_version();
        [DllImport(Library)] internal static extern void hapfem_config_default(out NativeConfig config);
        [DllImport(Library)]
        internal static extern int hapfem_open(ref NativeConfig config, int timeoutMs, out IntPtr session);
        [DllImport(Library)]
        internal static extern int hapfem_connect(ref NativeConfig config, out IntPtr session);
        [DllImport(Library)] internal static extern int hapfem_get_state(SessionHandle session, out int state);
        [DllImport(Library)] internal static extern void hapfem_close(IntPtr session);
        [DllImport(Library)]
        internal static extern int hapfem_send_pose(SessionHandle session, ref Vec3 positionM,
                                                    ref Quat orientation, ref Vec3 velocityMPerS,
                                                    out uint sequence);
        [DllImport(Library)]
        internal static extern int hapfem_get_contact_model(SessionHandle session, out ContactModel model);
        [DllImport(Library)] internal static extern int hapfem_get_status(SessionHandle session, out Status status);
        [DllImport(Library)] internal static extern int hapfem_get_world(SessionHandle session, out World world);
        [DllImport(Library)] internal static extern int hapfem_get_stats(SessionHandle session, out Stats stats);
        [DllImport(Library)]
        internal static extern int hapfem_get_mesh(SessionHandle session, float[] positionsM,
                                                   UIntPtr maxVertices, uint[] triangles,
                                                   UIntPtr maxTriangles, out UIntPtr vertexCount,
                                                   out UIntPtr triangleCount);
        [DllImport(Library)]
        internal static extern int hapfem_get_frame(SessionHandle session, float[] positionsM,
                                                    UIntPtr maxVertices, out uint frameId);
        [DllImport(Library)] internal static extern int hapfem_next_event(SessionHandle session, out Event e);
        [DllImport(Library)]
        internal static extern int hapfem_send_command(SessionHandle session, int kind,
                                                       [MarshalAs(UnmanagedType.LPStr)] string argument,
                                                       out uint commandId);
        [DllImport(Library)]
        internal static extern int hapfem_command(SessionHandle session, int kind,
                                                  [MarshalAs(UnmanagedType.LPStr)] string argument,
                                                  int timeoutMs);
        [DllImport(Library)] internal static extern long hapfem_now_ns();
        [DllImport(Library)] internal static extern IntPtr hapfem_last_error();
        [DllImport(Library)] internal static extern IntPtr hapfem_version();

        [DllImport(Library)] internal static extern void hapfem_vector_from_unity(ref Vec3 unity, out Vec3 hapfem);
        [DllImport(Library)] internal static extern void hapfem_vector_to_unity(ref Vec3 hapfem, out Vec3 unity);
        [DllImport(Library)] internal static extern void hapfem_rotation_from_unity(ref QuatXyzw unity, out Quat hapfem);
        [DllImport(Library)] internal static extern void hapfem_rotation_to_unity(ref Quat hapfem, out QuatXyzw unity);

        internal static string LastError()
        {
            return Marshal.PtrToStringAnsi(hapfem_last_error()) ?? "";
        }
    }

    // hapfem_config. Strings are pointers the Session fills for the one call that reads them.
    [StructLayout(LayoutKind.Sequential)]
    internal struct NativeConfig
    {
        public uint StructSize;
        public IntPtr Host;
        public ushort Port;
        public int Role;
        public IntPtr ClientName;
        public double MaxForceN, MaxStiffnessNPerM, MaxDampingNSPerM;
        public double ProxyStatesHz, VertexFramesHz, StatsHz;
        public int FetchMesh;
        public uint EventMask;
    }
}
