// Unity's conventions to and from the server's, by the C API's helpers (one rule, in C):
// Unity is left-handed and y up with Quaternion (x, y, z, w); the server right-handed and z up
// with (w, x, y, z). Server (x, y, z) = Unity (x, z, y), for positions, velocities and forces.
namespace Hapfem
{
    public static class Conventions
    {
        public static Vec3 FromUnity(Vec3 unity)
        {
            Vec3 hapfem;
            NativeMethods.hapfem_vector_from_unity(ref unity, out hapfem);
            return hapfem;
        }

        public static Vec3 ToUnity(Vec3 hapfem)
        {
            Vec3 unity;
            NativeMethods.hapfem_vector_to_unity(ref hapfem, out unity);
            return unity;
        }

        public static Quat FromUnity(QuatXyzw unity)
        {
            Quat hapfem;
            NativeMethods.hapfem_rotation_from_unity(ref unity, out hapfem);
            return hapfem;
        }

        public static QuatXyzw ToUnity(Quat hapfem)
        {
            QuatXyzw unity;
            NativeMethods.hapfem_rotation_to_unity(ref hapfem, out unity);
            return unity;
        }
    }
}
