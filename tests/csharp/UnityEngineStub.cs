// The few UnityEngine types the package's samples use, with Unity's signatures, so that mcs can
// compile the samples here (Unity itself cannot run on this machine). Compile-only: nothing
// here behaves like Unity.
namespace UnityEngine
{
    public struct Vector3
    {
        public float x, y, z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
    }
    public struct Quaternion
    {
        public float x, y, z, w;
        public static Quaternion Inverse(Quaternion rotation) { return rotation; }
        public static Quaternion operator *(Quaternion lhs, Quaternion rhs) { return lhs; }
    }
    public class Object { }
    public class Component : Object
    {
        public Transform transform { get { return null; } }
        public T GetComponent<T>() { return default(T); }
    }
    public class Behaviour : Component { }
    public class MonoBehaviour : Behaviour { }
    public class Transform : Component
    {
        public Vector3 position { get; set; }
        public Quaternion rotation { get; set; }
        public Vector3 InverseTransformPoint(Vector3 position) { return position; }
    }
    public sealed class Mesh : Object
    {
        public Vector3[] vertices { get; set; }
        public int[] triangles { get; set; }
        public void MarkDynamic() { }
        public void RecalculateNormals() { }
        public void RecalculateBounds() { }
    }
    public sealed class MeshFilter : Component
    {
        public Mesh mesh { get; set; }
    }
    public static class Debug
    {
        public static void LogWarning(object message) { }
    }
    public sealed class TooltipAttribute : System.Attribute
    {
        public TooltipAttribute(string tooltip) { }
    }
    public sealed class RequireComponent : System.Attribute
    {
        public RequireComponent(System.Type requiredComponent) { }
    }
}
