// The C# binding (clients/unity/com.hapfem.client/Runtime, the Hapfem assembly) against the real
// hapfemd on 127.0.0.1 (run_csharp_tests.sh starts it; its port in HAPFEM_PORT). NUnit 2.6.
using System;
using System.Runtime.InteropServices;
using System.Threading;
using Hapfem;
using NUnit.Framework;

[TestFixture]
public class HapfemTests
{
    static ushort Port { get { return ushort.Parse(Environment.GetEnvironmentVariable("HAPFEM_PORT")); } }

    static SessionConfig Config(Role role)
    {
        return new SessionConfig { Port = Port, Role = role, ClientName = "csharp-test" };
    }

    // Drains events until one satisfies done, for at most timeoutMs.
    static bool WaitForEvent(Session session, int timeoutMs, Func<Event, bool> done)
    {
        var until = DateTime.UtcNow.AddMilliseconds(timeoutMs);
        while (DateTime.UtcNow < until)
        {
            Event e;
            while (session.TryNextEvent(out e)) if (done(e)) return true;
            Thread.Sleep(2);
        }
        return false;
    }

    [Test]
    public void TheStructsAreLaidOutAsTheHeaderLaysThemOut()
    {
        // Sizes worked out from hapfem_client.h by C's rules (8-byte alignment of doubles and
        // 64-bit integers), and the library's own struct_size for the config.
        NativeConfig config;
        NativeMethods.hapfem_config_default(out config);
        Assert.AreEqual(Marshal.SizeOf(typeof(NativeConfig)), (int)config.StructSize);
        Assert.AreEqual(88, Marshal.SizeOf(typeof(NativeConfig)));
        Assert.AreEqual(224, Marshal.SizeOf(typeof(ContactModel)));
        Assert.AreEqual(88, Marshal.SizeOf(typeof(Status)));
        Assert.AreEqual(88, Marshal.SizeOf(typeof(Stats)));
        Assert.AreEqual(72, Marshal.SizeOf(typeof(World)));
        Assert.AreEqual(352, Marshal.SizeOf(typeof(Event)));
        Assert.AreEqual(NativeMethods.AbiVersion, NativeMethods.hapfem_abi_version());
        StringAssert.Contains("protocol 1", Session.LibraryVersion);
    }

    [Test]
    public void AConnectReturnsAtOnceAndAPressIsFelt()
    {
        using (Session session = Session.Connect(Config(Role.Haptic)))
        {
            Assert.AreNotEqual(SessionState.Closed, session.State);
            Assert.IsTrue(WaitForEvent(session, 5000, e => e.Kind == EventKind.State), "no state event");
            Assert.AreEqual(SessionState.Connected, session.State);
            // Lower a probe onto the beam at 2 cm/s from 4 cm over its top face (z = 0.05 m),
            // for at most 4 s, until the force reaches 0.5 N.
            var position = new Vec3(0.2, 0.0, 0.11);
            double felt = 0;
            ContactModel model = new ContactModel();
            uint sequence = 0;
            for (int tick = 0; tick < 4000 && felt < 0.5; ++tick)
            {
                position.Z -= 0.02e-3;
                Assert.IsTrue(session.SendPose(position, Quat.Identity, new Vec3(0, 0, -0.02), out sequence));
                if (session.TryGetContactModel(out model)) felt = Math.Max(felt, model.ForceN.Length);
                Thread.Sleep(1);
            }
            Assert.GreaterOrEqual(felt, 0.3, "the probe felt " + felt + " N");
            Assert.Greater(model.ForceN.Z, 0.0);  // the beam pushes the probe up
            // The fields are where the header has them: the model answers a pose we sent.
            Assert.AreEqual(0.2, model.PosePositionM.X, 1e-6);
            Assert.AreEqual(0.0, model.PosePositionM.Y, 1e-6);
            Assert.Less(model.PosePositionM.Z, 0.11);
            Assert.AreEqual(1.0, model.PoseOrientation.W, 1e-6);
            Assert.LessOrEqual(model.PoseSequence, sequence);
            Assert.Greater(model.SimTick, 0ul);
            Assert.AreNotEqual(0u, model.Flags & (uint)ContactFlags.InContact);
            World world;
            Assert.IsTrue(session.TryGetWorld(out world));
            Assert.AreEqual(ToolShape.Sphere, world.ToolShape);
            Assert.AreEqual(0.02, world.ToolRadiusM, 1e-7);  // the daemon's default tool
            Assert.AreEqual(1.0, world.Up.Z, 0.0);
            Status status = session.Status;
            Assert.AreEqual(1, status.Connected);
            Assert.AreEqual(1000.0, status.TickRateHz);
            Assert.Greater(status.ContactModels, 100ul);
        }
    }

    [Test]
    public void AViewerGetsTheMeshAndAFrameAtRestOnIt()
    {
        SessionConfig config = Config(Role.Viewer);
        config.FetchMesh = true;
        config.VertexFramesHz = 30;
        using (Session session = Session.Connect(config))
        {
            Assert.IsTrue(WaitForEvent(session, 5000, e => e.Kind == EventKind.Mesh), "no mesh");
            float[] rest;
            uint[] triangles;
            Assert.IsTrue(session.TryGetMesh(out rest, out triangles));
            Assert.AreEqual(session.Status.VertexCount * 3, (uint)rest.Length);
            Assert.AreEqual(session.Status.TriangleCount * 3, (uint)triangles.Length);
            foreach (uint index in triangles) Assert.Less(index, session.Status.VertexCount);
            Assert.IsTrue(WaitForEvent(session, 5000, e => e.Kind == EventKind.Frame), "no frame");
            var frame = new float[rest.Length];
            uint id;
            Assert.IsTrue(session.TryGetFrame(frame, out id));
            Assert.Greater(id, 0u);
            // Nobody presses; the default beam hangs under gravity. Euler-Bernoulli gives its
            // static tip sag: rho g A L^4 / (8 E I) = 98.1 N/m * 0.4^4 m^4 / (8 * 5e5 Pa *
            // 8.33e-6 m^4) = 7.5 cm; released from rest it swings to at most twice that.
            double largest = 0;
            for (int i = 0; i < rest.Length; ++i) largest = Math.Max(largest, Math.Abs(frame[i] - rest[i]));
            Assert.Less(largest, 0.16);
            Assert.Greater(largest, 1e-3, "the frame should show the beam moved from rest");
            Assert.IsFalse(session.TryGetFrame(new float[rest.Length - 3], out id));  // too small
        }
    }

    [Test]
    public void ACommandsResultComesAsAnEvent()
    {
        using (Session session = Session.Open(Config(Role.Viewer), 5000))
        {
            uint id = session.SendCommand(Command.LoadScene, "no_such_scene.toml");
            Assert.Greater(id, 0u);
            Event result = new Event();
            Assert.IsTrue(WaitForEvent(session, 5000, e => { result = e; return e.Kind == EventKind.CommandResult; }));
            Assert.AreEqual(id, result.CommandId);
            Assert.AreEqual(Result.Rejected, result.Status);
            // By default a viewer may not change what a haptic user feels; a haptic session may.
            Assert.AreEqual(Result.Rejected, session.RunCommand(Command.Reset, null, 5000));
        }
        using (Session haptic = Session.Open(Config(Role.Haptic), 5000))
        {
            Assert.AreEqual(Result.Ok, haptic.RunCommand(Command.Reset, null, 5000));
        }
    }

    [Test]
    public void PosesAndModelReadsAllocateNothing()
    {
        using (Session session = Session.Open(Config(Role.Haptic), 5000))
        {
            var position = new Vec3(0.2, 0.0, 0.2);
            uint sequence;
            ContactModel model;
            Event e;
            for (int i = 0; i < 100; ++i) session.SendPose(position, Quat.Identity, new Vec3(), out sequence);
            long before = GC.GetTotalMemory(false);
            int collections = GC.CollectionCount(0);
            for (int i = 0; i < 20000; ++i)
            {
                session.SendPose(position, Quat.Identity, new Vec3(), out sequence);
                session.TryGetContactModel(out model);
                session.TryNextEvent(out e);
            }
            long grown = GC.GetTotalMemory(false) - before;
            // 20,000 rounds of three calls: one allocation of even 16 bytes each would be 960 kB.
            Assert.Less(grown, 64 * 1024, "the managed heap grew by " + grown + " bytes");
            Assert.AreEqual(collections, GC.CollectionCount(0));
        }
    }

    [Test]
    public void AnUnansweredOpenThrowsNoAnswer()
    {
        SessionConfig config = Config(Role.Haptic);
        config.Port = (ushort)(Port == 65535 ? 65534 : Port + 1);  // nobody answers there
        var e = Assert.Throws<HapfemException>(() => Session.Open(config, 300));
        Assert.AreEqual(Result.NoAnswer, e.Result);
    }

    [Test]
    public void AUnityYawOfNinetyDegreesIsATurnOfMinusNinetyAboutTheServersZ()
    {
        double h = Math.Sqrt(0.5);
        Quat q = Conventions.FromUnity(new QuatXyzw(0, h, 0, h));  // Quaternion.Euler(0, 90, 0)
        Assert.AreEqual(h, q.W, 1e-15);
        Assert.AreEqual(0.0, q.X, 1e-15);
        Assert.AreEqual(0.0, q.Y, 1e-15);
        Assert.AreEqual(-h, q.Z, 1e-15);
        Vec3 v = Conventions.FromUnity(new Vec3(1, 2, 3));
        Assert.AreEqual(1.0, v.X);
        Assert.AreEqual(3.0, v.Y);
        Assert.AreEqual(2.0, v.Z);
        QuatXyzw back = Conventions.ToUnity(q);
        Assert.AreEqual(h, back.Y, 1e-15);
        Assert.AreEqual(h, back.W, 1e-15);
    }
}
