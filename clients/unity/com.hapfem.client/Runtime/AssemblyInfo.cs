// The binding's tests (tests/csharp) check the native structs' layout, which is internal.
using System.Runtime.CompilerServices;

[assembly: InternalsVisibleTo("HapfemTests")]
