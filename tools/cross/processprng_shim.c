/*
 * TEST-ONLY shim of bcryptprimitives.dll for Wine 8.0 (never shipped in an FMU).
 *
 * Rust's standard library for x86_64-pc-windows-gnu draws its random bytes
 * (HashMap keys) from ProcessPrng in bcryptprimitives.dll, which every
 * Windows since Windows 10 provides and Wine 8.0 does not: without this
 * shim neither the cross-compiled test programs nor the FMU's DLL load
 * under Wine. tools/cross/wine-run.sh builds it and puts it beside the test
 * program, where the Windows loader looks first.
 *
 * ProcessPrng(data, len) fills `data` and always returns TRUE; here it is
 * RtlGenRandom (exported by advapi32 as SystemFunction036), in chunks,
 * since RtlGenRandom takes a 32-bit length.
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len)
{
    while (len > 0) {
        ULONG chunk = len > 0x40000000u ? 0x40000000u : (ULONG)len;
        if (!SystemFunction036(data, chunk)) {
            /* The real ProcessPrng never fails; stop the test loudly. */
            ExitProcess(70);
        }
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
