"""A chain of Dynamixel X-series servos simulated on a pty, for hp_wrist's
Dynamixel bus: built on the official Dynamixel SDK's Protocol 2.0 packet
definitions (its CRC, stuffing, instruction codes and group packets).

Every instruction packet hp_wrist writes is split off the byte stream, its
CRC checked, and compared byte for byte with the packet the SDK makes for
the same instruction and parameters (GroupSyncWrite, GroupSyncRead,
readTx); the servos then act on it (goal, torque, profile velocity) and
answer reads with status packets from their control table. Faults are set
on the fly: servos that stay silent, a hardware error, replies with a bad
CRC."""
import os
import select
import threading
import time
import tty

from dynamixel_sdk import GroupSyncRead, GroupSyncWrite
from dynamixel_sdk.protocol2_packet_handler import Protocol2PacketHandler
from dynamixel_sdk.robotis_def import (BROADCAST_ID, INST_READ, INST_STATUS, INST_SYNC_READ, INST_SYNC_WRITE,
                                       INST_WRITE)

ADDR_TORQUE, ADDR_HW_ERROR, ADDR_PROFILE_VELOCITY, ADDR_GOAL, ADDR_PRESENT = 64, 70, 112, 116, 132
READ_LEN = 15  # Present Position .. Present Temperature


class CapturePort:
    """The SDK's port handler, as far as its packet builders use it: keeps what they write."""

    def __init__(self):
        self.is_using = False
        self.out = b""

    def clearPort(self):
        pass

    def writePort(self, packet):
        self.out = bytes(packet)
        return len(packet)

    def setPacketTimeout(self, n):
        pass


def le(v, n):
    return [(int(v) >> (8 * k)) & 0xFF for k in range(n)]


class Chain(threading.Thread):
    def __init__(self, ids):
        super().__init__(daemon=True)
        self.ph = Protocol2PacketHandler()
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.path = os.ttyname(self.slave)
        self.servos = {i: {"torque": 0, "goal": None, "profile_velocity": None, "position": 2048,
                           "temperature": 36, "hw_error": 0} for i in ids}
        self.lock = threading.Lock()
        self.log = []            # (time, instruction, {id: value} or params) for every packet
        self.mismatches = []     # packets that differ from the SDK's
        self.bad_packets = 0     # packets with a bad CRC or header from hp_wrist (must stay 0)
        self.silent = set()      # ids that do not answer
        self.corrupt = 0         # the next N status packets go with a bad CRC
        self.sync_reads = 0
        self.on_sync_read = None  # called with the count of sync reads (faults by time)
        self._halt = False
        self.buf = b""

    # --- the SDK's packets for an instruction
    def sdk_sync_write(self, addr, length, items):
        port = CapturePort()
        g = GroupSyncWrite(port, self.ph, addr, length)
        for i, data in items:
            assert g.addParam(i, list(data))
        g.txPacket()
        return port.out

    def sdk_sync_read(self, addr, length, ids):
        port = CapturePort()
        g = GroupSyncRead(port, self.ph, addr, length)
        for i in ids:
            assert g.addParam(i)
        g.txPacket()
        return port.out

    def sdk_read(self, i, addr, length):
        port = CapturePort()
        self.ph.readTx(port, i, addr, length)
        return port.out

    def status(self, i, error, data):
        pkt = [0xFF, 0xFF, 0xFD, 0x00, i, 0, 0, INST_STATUS, error] + list(data) + [0, 0]
        pkt[5], pkt[6] = le(len(data) + 4, 2)
        pkt = self.ph.addStuffing(pkt)
        n = len(pkt)
        crc = self.ph.updateCRC(0, pkt, n - 2)
        pkt[n - 2], pkt[n - 1] = crc & 0xFF, crc >> 8
        if self.corrupt:
            self.corrupt -= 1
            pkt[n - 1] ^= 0x55
        return bytes(pkt)

    # --- the chain
    def table_bytes(self, s):
        pos = s["goal"] if s["torque"] and s["goal"] is not None else s["position"]
        s["position"] = pos
        return le(pos, 4) + le(0, 4) + le(pos, 4) + le(50, 2) + [s["temperature"]]

    def handle(self, pkt):
        inst, p = pkt[7], list(pkt[8:-2])
        now = time.monotonic()
        if inst == INST_SYNC_WRITE:
            addr, length = p[0] | p[1] << 8, p[2] | p[3] << 8
            items = [(p[k], bytes(p[k + 1:k + 1 + length])) for k in range(4, len(p), 1 + length)]
            if self.sdk_sync_write(addr, length, items) != pkt:
                self.mismatches.append(pkt)
            vals = {i: int.from_bytes(d, "little") for i, d in items}
            self.log.append((now, ("sync_write", addr), vals))
            key = {ADDR_TORQUE: "torque", ADDR_GOAL: "goal", ADDR_PROFILE_VELOCITY: "profile_velocity"}.get(addr)
            for i, v in vals.items():
                if i in self.servos and key and not (key == "torque" and self.servos[i]["hw_error"]):
                    self.servos[i][key] = v
            return b""
        if inst == INST_SYNC_READ:
            addr, length, ids = p[0] | p[1] << 8, p[2] | p[3] << 8, p[4:]
            if self.sdk_sync_read(addr, length, ids) != pkt:
                self.mismatches.append(pkt)
            self.log.append((now, ("sync_read", addr), ids))
            self.sync_reads += 1
            if self.on_sync_read:
                self.on_sync_read(self, self.sync_reads)
            out = b""
            for i in ids:
                s = self.servos.get(i)
                if s is None or i in self.silent:
                    continue
                out += self.status(i, 0x80 if s["hw_error"] else 0, self.table_bytes(s)[:length])
            return out
        if inst == INST_READ and pkt[4] != BROADCAST_ID:
            i, addr, length = pkt[4], p[0] | p[1] << 8, p[2] | p[3] << 8
            if self.sdk_read(i, addr, length) != pkt:
                self.mismatches.append(pkt)
            self.log.append((now, ("read", addr), [i]))
            s = self.servos.get(i)
            if s is None or i in self.silent or addr != ADDR_HW_ERROR:
                return b""
            return self.status(i, 0x80 if s["hw_error"] else 0, [s["hw_error"]])
        if inst == INST_WRITE:
            self.mismatches.append(pkt)  # hp_wrist writes nothing one servo at a time
        return b""

    def packets(self):
        """Split complete packets off the stream."""
        out = []
        while True:
            h = self.buf.find(b"\xff\xff\xfd\x00")
            if h < 0:
                self.buf = self.buf[-3:]
                return out
            if h:
                self.bad_packets += 1  # bytes between packets
            self.buf = self.buf[h:]
            if len(self.buf) < 7:
                return out
            n = 7 + (self.buf[5] | self.buf[6] << 8)
            if len(self.buf) < n:
                return out
            pkt, self.buf = self.buf[:n], self.buf[n:]
            crc = self.ph.updateCRC(0, list(pkt), n - 2)
            if crc != (pkt[-2] | pkt[-1] << 8):
                self.bad_packets += 1
                continue
            out.append(pkt)

    def run(self):
        while not self._halt:
            r, _, _ = select.select([self.master], [], [], 0.05)
            if not r:
                continue
            try:
                data = os.read(self.master, 4096)
            except OSError:
                return
            self.buf += data
            for pkt in self.packets():
                with self.lock:
                    reply = self.handle(pkt)
                if reply:
                    try:
                        os.write(self.master, reply)
                    except OSError:  # unplugged by a test
                        return

    def settle(self, quiet=0.3):
        """Wait until the packets written so far are handled (nothing new for `quiet` seconds)."""
        n = -1
        while n != len(self.log):
            n = len(self.log)
            time.sleep(quiet)

    def unplug(self):
        """The adapter goes: hp_wrist's reads and writes fail (EIO)."""
        self._halt = True
        os.close(self.master)

    def stop(self):
        self._halt = True
        if self.is_alive() and threading.current_thread() is not self:
            self.join(2)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass

    def writes(self, addr):
        """[(time, {id: value})] of every sync write to addr."""
        return [(t, v) for t, what, v in self.log if what == ("sync_write", addr)]
