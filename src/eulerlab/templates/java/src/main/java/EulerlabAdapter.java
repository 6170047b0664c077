// eulerlab template (Java): a program that speaks eulerlab's line protocol on stdin/stdout.
//
// It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
// Fill in compose and decompose in the first marked region below and, if you have them, the
// quaternion functions in the second (optional); everything else is the protocol.
//
//   build:  mvn -q -B package
//   check:  eulerlab check exec:'java -cp target/classes EulerlabAdapter' --seq {{SEQ}}
//
// Protocol (one request line in, one response line out, flushed):
//   compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//   decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//   from_quaternion <seq> <n> q1 q2 q3 q4 ... n rows of 4 components, in QUATERNION_LAYOUT
//   to_quaternion <seq> <n> a11 a12 a13 ...   n rows of 3 angles
//   -> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
// Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.

import java.io.BufferedReader;
import java.io.IOException;
import java.io.InputStreamReader;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.util.LinkedHashMap;
import java.util.Map;
import java.util.function.UnaryOperator;

public final class EulerlabAdapter {
    private EulerlabAdapter() {}

    /**
     * Refuse a row (bad input: NaN, a reflection, ...): eulerlab counts a refusal as the right answer
     * to bad input (a ValueError) and as a failure on valid input. Any other exception is a bug: it
     * ends the program, which eulerlab reports as a crash on that row.
     */
    static IllegalArgumentException refuse(String message) {
        return new IllegalArgumentException(message);
    }

    // ==== eulerlab: your implementation below ====
    // compose: 3 angles of {{SEQ}} in argument order (radians) -> R, 9 entries row-major (r[3 * i + j] = R_ij).
    // decompose: R, 9 entries row-major -> 3 angles (canonical box: {{RANGES}}).
    static double[] compose(double[] a) {
        throw refuse("not implemented");
    }

    static double[] decompose(double[] r) {
        throw refuse("not implemented");
    }
    // ==== eulerlab: end of your implementation ====

    // ==== eulerlab: your quaternion functions below (optional) ====
    // fromQuaternion: q, 4 components in QUATERNION_LAYOUT -> 3 angles (canonical box as for decompose).
    // toQuaternion: 3 angles of {{SEQ}} (radians) -> q, 4 components in QUATERNION_LAYOUT (either sign).
    // Hamilton quaternions (v -> q v q*); a q that is not unit stands for q / |q|.
    // Offer them by naming their component order: QUATERNION_LAYOUT = "wxyz" (w first) or "xyzw" (w last);
    // "" offers neither. With quaternion functions only, set MATRICES = false (compose and decompose are
    // then not offered; a program with only quaternion functions is a complete target).
    static final String QUATERNION_LAYOUT = "";
    static final boolean MATRICES = true;

    static double[] fromQuaternion(double[] q) {
        throw refuse("not implemented");
    }

    static double[] toQuaternion(double[] a) {
        throw refuse("not implemented");
    }
    // ==== eulerlab: end of your quaternion functions ====

    static final String SEQ = "{{SEQ}}";

    /** One request kind: its function and the number of values in a row (0: one per axis of the request's sequence). */
    record Op(UnaryOperator<double[]> fn, int perRow) {}

    /** The request kinds the program answers, in the hello's order. */
    static final Map<String, Op> OPS = new LinkedHashMap<>();

    static {
        if (MATRICES) {
            OPS.put("compose", new Op(EulerlabAdapter::compose, 0));
            OPS.put("decompose", new Op(EulerlabAdapter::decompose, 9));
        }
        if (!QUATERNION_LAYOUT.isEmpty()) {
            OPS.put("from_quaternion", new Op(EulerlabAdapter::fromQuaternion, 4));
            OPS.put("to_quaternion", new Op(EulerlabAdapter::toQuaternion, 0));
        }
    }

    static void putNumber(StringBuilder out, double x) {
        // Double.toString reads back as x; it writes NaN, Infinity and -Infinity as the protocol does.
        out.append(Double.toString(x));
    }

    static void putRefusal(StringBuilder out, String message) {
        String text = message == null || message.isEmpty() ? "refused" : message.replaceAll("\\s", "_");
        out.append('!').append(text);
    }

    /** The response to one request line ("error ..." for a malformed request). */
    static String answer(String line) {
        String[] toks = line.trim().split("\\s+");
        Op op = toks.length >= 3 ? OPS.get(toks[0]) : null;
        if (op == null) {
            return "error expected '" + String.join("|", OPS.keySet()) + " <seq> <n> values...'";
        }
        String seq = toks[1];
        int width = op.perRow() == 0 ? seq.length() : op.perRow();
        long n;
        try {
            n = Long.parseLong(toks[2]);
        } catch (NumberFormatException e) {
            n = -1;
        }
        if (n < 0 || toks.length != 3 + n * width) {
            return "error expected <n> and then n rows of " + width + " numbers";
        }
        StringBuilder out = new StringBuilder(24 * toks.length + 16).append("ok ").append(n);
        for (int row = 0; row < n; row++) {
            out.append(' ');
            double[] values = new double[width];
            boolean parsed = true;
            for (int k = 0; k < width; k++) {
                try {
                    values[k] = Double.parseDouble(toks[3 + row * width + k]); // reads NaN, Infinity too
                } catch (NumberFormatException e) {
                    parsed = false;
                }
            }
            if (!parsed) {
                putRefusal(out, "unreadable number");
                continue;
            }
            if (!seq.equals(SEQ)) {
                putRefusal(out, "this program implements " + SEQ + ", not " + seq);
                continue;
            }
            try {
                double[] result = op.fn().apply(values);
                for (int k = 0; k < result.length; k++) {
                    if (k > 0) {
                        out.append(' ');
                    }
                    putNumber(out, result[k]);
                }
            } catch (IllegalArgumentException e) {
                putRefusal(out, e.getMessage());
            }
        }
        return out.toString();
    }

    public static void main(String[] args) throws IOException {
        BufferedReader in = new BufferedReader(new InputStreamReader(System.in, StandardCharsets.UTF_8), 1 << 20);
        PrintStream out = new PrintStream(System.out, false, StandardCharsets.UTF_8);
        String layout = QUATERNION_LAYOUT.isEmpty() ? "" : " quaternion_layout=" + QUATERNION_LAYOUT;
        out.println("hello eulerlab-protocol 2 name=eulerlab-java-template version=0.2.0 conventions=" + SEQ
                + " ops=" + String.join(",", OPS.keySet()) + layout + " degrees=0 batch=0");
        out.flush();
        String line;
        while ((line = in.readLine()) != null) {
            if (line.isBlank()) {
                continue;
            }
            out.println(answer(line));
            out.flush(); // eulerlab waits for each line
        }
    }
}
